//! The viewer's command line without a display: clear errors, never a panic.

use crate::common;
use common::acroboter;

/// `acroboter view ARGS` with no display to open a window on: its exit code and stderr.
fn view(args: &[&str]) -> (Option<i32>, String) {
    let out = acroboter(["view"])
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .run();
    (out.code(), out.stderr)
}

#[test]
fn without_a_display_the_viewer_says_how_to_run_it() {
    let (code, err) = view(&["--exit-after", "1"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.starts_with("error: the window could not be opened"),
        "{err}"
    );
    assert!(err.contains("xvfb-run"), "no hint in: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_viewer_options_name_the_option_the_value_and_the_rule() {
    let (code, err) = view(&["--size", "100x100"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("--size") && err.contains("100x100") && err.contains("200"),
        "{err}"
    );
    let (code, err) = view(&["--msaa", "3"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("--msaa 3") && err.contains("1 or 4"), "{err}");
    let (code, err) = view(&["--exit-after=-2"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("--exit-after") && err.contains("-2"), "{err}");
    let (code, err) = view(&["--path", "no/such/moves.ron"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("no/such/moves.ron"), "{err}");
}
