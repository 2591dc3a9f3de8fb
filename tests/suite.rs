//! The integration tests in one binary: one link instead of one per file, and the test
//! harness runs every file's tests side by side on all cores (`cargo test --release`; one
//! file's tests: `cargo test --release --test suite tank_static::`). Only
//! `tests/allocation.rs` and `tests/log_fuzz.rs` stay binaries of their own: their
//! counting global allocators must not see other tests.

mod common;

mod analytic_thesis;
mod bad_input;
mod chain_modes;
mod checkpoint;
mod cli;
mod cli_road;
mod contact_width;
mod default_step;
mod docs;
mod energy_balance;
mod ground_friction;
mod implicit;
mod implicit_settle;
mod jacobian;
mod layout;
mod log_damage;
mod mcap_log;
mod modal_numerics;
mod model_check;
mod outputs;
mod pair_finding;
mod plots;
mod ride;
mod ride_studies;
mod rigid_body;
mod road_iso8608;
mod run_modal;
mod signal_scipy;
mod svg_text;
mod sweep;
mod tank_static;
mod tensioner;
mod track_wrap;
