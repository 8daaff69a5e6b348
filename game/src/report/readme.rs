//! Tables written into the README between two markers.

use std::path::Path;

use anyhow::{Context, Result, bail};

/// The start marker of the README block the stability tables go into.
pub const BEGIN: &str = "<!-- stability -->";
/// Its end marker.
pub const END: &str = "<!-- /stability -->";

/// The README's text and the byte range between the markers (an error that says what to do
/// when there is no such block).
pub fn readme_block(path: &Path) -> Result<(String, usize, usize)> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "{}: cannot read the README to update (--readme - for none)",
            path.display()
        )
    })?;
    let (Some(i), Some(j)) = (text.find(BEGIN), text.find(END)) else {
        bail!(
            "{}: no {BEGIN} ... {END} block to put the tables in (--readme - for none)",
            path.display()
        );
    };
    if j < i {
        bail!("{}: {END} comes before {BEGIN}", path.display());
    }
    Ok((text, i + BEGIN.len(), j))
}

/// Replaces the README's block between the markers with `md`.
pub fn update_readme(path: &Path, md: &str) -> Result<()> {
    let (text, i, j) = readme_block(path)?;
    let new = format!("{}\n{md}{}", &text[..i], &text[j..]);
    engine::scene_io::write_atomically(path, new.as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    println!("{}: tables updated", path.display());
    Ok(())
}
