//! Every scene file and replay under `assets/`, broken on purpose (fixed seeds): a byte
//! flipped, the file cut short, a stretch of it repeated. Loading a broken file never panics
//! or hangs: it loads (what is left may still be valid) or fails with one line that names the
//! file.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use rand::{Rng, SeedableRng};

/// How long one load may take before it counts as a hang.
const LOAD_LIMIT: Duration = Duration::from_secs(30);

fn assets(dir: &str) -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("assets")
        .join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

/// The `k`-th broken copy of `bytes`: a bit flipped, the end cut off, or a stretch repeated.
fn mutant(bytes: &[u8], k: usize, rng: &mut impl Rng) -> Vec<u8> {
    let n = bytes.len();
    let at = rng.random_range(0..n);
    match k % 3 {
        0 => {
            let mut b = bytes.to_vec();
            b[at] ^= 1 << rng.random_range(0..8);
            b
        }
        1 => bytes[..at].to_vec(),
        _ => {
            let len = rng.random_range(1..=(n - at).min(64));
            let mut b = bytes[..at + len].to_vec();
            b.extend_from_slice(&bytes[at..]);
            b
        }
    }
}

/// Runs `load` on `path` on a thread of its own: its error, one line, if it fails; a panic
/// or a hang fails the test.
fn checked(path: &Path, load: fn(&Path) -> Result<(), String>) {
    let (tx, rx) = mpsc::channel();
    let p = path.to_path_buf();
    std::thread::spawn(move || {
        let _ = tx.send(load(&p));
    });
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    match rx.recv_timeout(LOAD_LIMIT) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            assert!(!e.contains('\n'), "{name}: more than one line: {e}");
            assert!(
                e.contains(&name),
                "{name}: the error does not name the file: {e}"
            );
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{name}: no answer in {LOAD_LIMIT:?}"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{name}: the load panicked"),
    }
}

/// Each of `files` broken `many` times (`few` for files over 100 kB), each copy written
/// under the original's name in a folder of its own and loaded by `load`.
fn mutate_all(
    files: &[PathBuf],
    (many, few): (usize, usize),
    load: fn(&Path) -> Result<(), String>,
) {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(31);
    let mut tried = 0;
    for f in files {
        let bytes = std::fs::read(f).unwrap();
        let count = if bytes.len() > 100_000 { few } else { many };
        for k in 0..count {
            let sub = dir.path().join(format!("m{tried}"));
            std::fs::create_dir(&sub).unwrap();
            let path = sub.join(f.file_name().unwrap());
            std::fs::write(&path, mutant(&bytes, k, &mut rng)).unwrap();
            checked(&path, load);
            tried += 1;
        }
    }
    assert!(tried > files.len(), "{tried} mutants");
}

fn load_scene(path: &Path) -> Result<(), String> {
    engine::scene_io::load_scene(path)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn load_replay(path: &Path) -> Result<(), String> {
    engine::replay::Replay::load(path)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn broken_scene_files_load_or_say_so_in_one_line() {
    mutate_all(&assets("scenes"), (12, 3), load_scene);
}

#[test]
fn broken_replays_load_or_say_so_in_one_line() {
    mutate_all(&assets("replays"), (24, 24), load_replay);
}
