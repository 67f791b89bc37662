//! Runs the `retroanim` binary the way a user does.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

#[path = "../common/mod.rs"]
mod common;

mod archives;
mod convert;
mod encode;
mod formats;
mod pose;
mod usage;

use common::{chars, data, error_line, failing_report, ok, ok_json, out_dir, run, text_of};
use test_support::manifest_cases;
