//! Binary STL (skeleton; see owner).
