//! encode tests.
