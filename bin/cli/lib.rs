//! # mapf-sat's command line
//!
//! Everything the six binaries share and the library does not know: the flags and their
//! help ([`args`], one module per command for the rest), the error every command can
//! stop with and its exit code ([`error`], the table in [`mapf_sat::exit`]), signal
//! handlers ([`signals`]), diagnostics and progress lines on stderr ([`diag`](mod@diag),
//! [`progress`]). Each `bin/mapf-*.rs` parses its flags, calls its command's `run` and
//! exits with [`finish`].
#![deny(missing_docs)]
#![deny(clippy::unwrap_used, clippy::expect_used)]

pub mod args;
pub mod batch;
pub mod decode;
pub mod diag;
pub mod drive;
pub mod encode;
pub mod error;
pub mod progress;
pub mod render;
pub mod signals;
pub mod validate;

pub use error::{finish, Error, Result};
