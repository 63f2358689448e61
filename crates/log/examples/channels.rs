//! List the channels of an MCAP log (a rehearsal's `run.mcap`, a live
//! session's recording), read with this crate's reader.
//!
//! Run: `cargo run -p acroboter-log --example channels -- rehearsal/run.mcap`.

use acroboter_log::Log;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        return Err("give the log's path: channels FILE.mcap".into());
    };
    let log = Log::open(std::path::Path::new(&path))?;
    for c in log.channels() {
        println!("{:<32} {}", c.topic, c.type_name);
    }
    Ok(())
}
