//! `game`: the binary users run.
//!
//! With no arguments it runs the main job: the viewer on a built-in scene where there is a
//! display, else a headless run that writes a picture and a JSON report (see the README).

fn main() {
    quiet_device_select();
    #[cfg(unix)]
    end_quietly_on_closed_pipe();
    game::cli::main();
}

/// Mesa's Vulkan device-selection layer asks Wayland for a display whenever adapters are
/// listed, and without one (no `XDG_RUNTIME_DIR`, as on a server or in CI) libwayland prints
/// "error: XDG_RUNTIME_DIR is invalid or not set" twice on every run that draws, which then
/// succeeds. With no Wayland session there is nothing for that layer to choose by, so it is
/// turned off (`NODEVICE_SELECT=1`, the switch its manifest names) unless the user set it.
/// A reader that stops reading (`game info | head`) ends the program as it ends any Unix
/// tool, by SIGPIPE at the next write, instead of a panic with a backtrace: Rust ignores the
/// signal and `println!` panics on the error that follows.
#[cfg(unix)]
#[allow(unsafe_code)]
fn end_quietly_on_closed_pipe() {
    // SAFETY: the default disposition restored before any thread exists; nothing else
    // handles SIGPIPE in this program.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
}

#[allow(unsafe_code)]
fn quiet_device_select() {
    let no_session = std::env::var_os("WAYLAND_DISPLAY").is_none()
        && std::env::var_os("XDG_RUNTIME_DIR").is_none();
    if no_session && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: the first thing `main` does, before any thread exists, so nothing reads the
        // environment while it changes.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
