//! glTF 2.0 binary (skeleton; see owner).
