//! `game`: the binary users run.
//!
//! With no arguments it runs the main job: the viewer on a built-in scene where there is a
//! display, else a headless run that writes a picture and a JSON report (see the README).

fn main() {
    quiet_device_select();
    game::cli::main();
}

/// Mesa's Vulkan device-selection layer asks Wayland for a display whenever adapters are
/// listed, and without one (no `XDG_RUNTIME_DIR`, as on a server or in CI) libwayland prints
/// "error: XDG_RUNTIME_DIR is invalid or not set" twice on every run that draws, which then
/// succeeds. With no Wayland session there is nothing for that layer to choose by, so it is
/// turned off (`NODEVICE_SELECT=1`, the switch its manifest names) unless the user set it.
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
