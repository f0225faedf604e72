//! clump (being written).
