//! solver tests.
