//! factory (being written).
