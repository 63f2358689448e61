//! The viewer: real windows under Xvfb, the panels drawn off-screen, live mode and log replay.

#[path = "../common/mod.rs"]
mod common;

mod cli_view;
mod viewer_live;
mod viewer_log;
mod viewer_panels;
mod viewer_window;
