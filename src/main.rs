//! `shpb-study`: the command-line program; its front end (parsing and reporting) is the
//! library's `command_line`, the work is in the library's layers.

fn main() -> std::process::ExitCode {
    shpb_study::command_line()
}
