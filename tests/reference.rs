//! reference tests (being written).
