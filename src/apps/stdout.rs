//! Text for stdout that ends quietly when its reader goes away.

/// Write `text` to stdout. A reader that went away (`acroboter … | head`)
/// is not an error of the command: the rest of the text is dropped and the
/// command goes on (its files are still written) and exits as it would have.
/// Any other failure to write to stdout is said once on stderr.
pub fn say_text(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        Err(e) => eprintln!("warning: cannot write to stdout: {e}"),
    }
}
