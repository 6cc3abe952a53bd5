//! The command line's tests, one binary: its commands, and the expected-output files of the
//! emitted code it formats.

mod cli;
mod golden;
