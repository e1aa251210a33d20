//! Build (skeleton).
