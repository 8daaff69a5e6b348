//! `game`: the binary users run.
//!
//! With no arguments it runs the main job: the viewer on a built-in scene where there is a
//! display, else a headless run that writes a picture and a JSON report (see the README).

fn main() {
    game::cli::main();
}
