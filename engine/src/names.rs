//! Object names: unique ones for what a file names alike, the name a user typed resolved to
//! one object (its own name or, where that is unique, the last part of its path), and the
//! near names to suggest when it matches nothing.

use std::collections::HashMap;

/// Unique, stable object names: a node's own name where no other object has it, else its node
/// path (`paths`: ancestor names and its own, joined by '/'), with `#k` (1-based, in document
/// order) where even the path is shared or is the bare name (a root node): UnityGLTF's 1,945
/// nodes all named `mesh` become `Building/Floor1/mesh`, ..., or `mesh#1`, `mesh#2` at the root.
pub fn unique_names<'a>(names: impl IntoIterator<Item = &'a str>, paths: &[String]) -> Vec<String> {
    fn counts<'k>(keys: impl Iterator<Item = &'k str>) -> HashMap<&'k str, usize> {
        let mut m = HashMap::new();
        for k in keys {
            *m.entry(k).or_default() += 1;
        }
        m
    }
    let names: Vec<&str> = names.into_iter().collect();
    let by_name = counts(names.iter().copied());
    let by_path = counts(paths.iter().map(String::as_str));
    let mut seen: HashMap<&str, usize> = HashMap::new();
    names
        .iter()
        .zip(paths)
        .map(|(&n, p)| {
            if by_name[n] == 1 {
                n.to_string()
            } else if by_path[p.as_str()] == 1 && p != n {
                p.clone()
            } else {
                let k = seen.entry(p.as_str()).or_default();
                *k += 1;
                format!("{p}#{k}")
            }
        })
        .collect()
}

/// The node's own name in a name [`unique_names`] made: the last part of its path, without
/// `#k`.
pub fn short_name(name: &str) -> &str {
    let last = name.rsplit_once('/').map_or(name, |(_, l)| l);
    match last.rsplit_once('#') {
        Some((base, k)) if !base.is_empty() && k.parse::<usize>().is_ok() => base,
        _ => last,
    }
}

/// The object `query` names among `names`: the one named so, else the only one whose
/// [`short_name`] it is; an error message listing them where several are, or the near names
/// where none is.
pub fn resolve<'a>(query: &str, names: &[&'a str]) -> Result<&'a str, String> {
    if let Some(&n) = names.iter().find(|&&n| n == query) {
        return Ok(n);
    }
    let by_short: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| short_name(n) == query)
        .collect();
    match by_short[..] {
        [one] => Ok(one),
        [] => Err(no_object_named(query, names.iter().copied())),
        _ => {
            let shown: Vec<String> = by_short.iter().take(5).map(|n| format!("'{n}'")).collect();
            let more = by_short.len() - shown.len();
            let more = if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            };
            Err(format!(
                "{} objects are named '{query}': give one of their unique names ({}{more})",
                by_short.len(),
                shown.join(", ")
            ))
        }
    }
}

/// The candidates nearest to `name` (by edit distance, ignoring case), best first: those within
/// a third of its length (at least 2 edits), or containing it; at most five.
pub fn near_names<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let want = name.to_lowercase();
    let limit = (want.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .filter_map(|c| {
            let lc = c.to_lowercase();
            let d = edit_distance(&want, &lc);
            (d <= limit || (!want.is_empty() && lc.contains(&want))).then_some((d, c))
        })
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.1 == b.1);
    scored.into_iter().take(5).map(|(_, c)| c).collect()
}

/// "no object named 'NAME'", with the near names (or, when none is near, the first names
/// there are) so that a typo is seen at once.
pub fn no_object_named<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let all: Vec<&str> = candidates.into_iter().collect();
    let near = near_names(name, all.iter().copied());
    if !near.is_empty() {
        let list: Vec<String> = near.iter().map(|n| format!("'{n}'")).collect();
        return format!(
            "no object named '{name}' (did you mean {}?)",
            list.join(", ")
        );
    }
    if all.is_empty() {
        return format!("no object named '{name}' (the scene has no objects)");
    }
    let shown: Vec<&str> = all.iter().copied().take(8).collect();
    let more = if all.len() > shown.len() {
        format!(", and {} more", all.len() - shown.len())
    } else {
        String::new()
    };
    format!(
        "no object named '{name}' (the objects: {}{more})",
        shown.join(", ")
    )
}

/// Edit distance over characters, a swap of two neighbours counting as one edit (optimal
/// string alignment): the typos people make.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, x) in d.iter_mut().enumerate().take(w) {
        *x = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_names_become_paths_then_indices_and_either_is_accepted() {
        let names = ["mesh", "mesh", "mesh", "door", "mesh"];
        let paths: Vec<String> = [
            "House/Roof/mesh",
            "House/Wall/mesh",
            "mesh",
            "House/door",
            "mesh",
        ]
        .map(String::from)
        .to_vec();
        let u = unique_names(names, &paths);
        assert_eq!(
            u,
            [
                "House/Roof/mesh",
                "House/Wall/mesh",
                "mesh#1",
                "door",
                "mesh#2"
            ]
        );
        let all: Vec<&str> = u.iter().map(String::as_str).collect();
        assert_eq!(resolve("House/Wall/mesh", &all), Ok("House/Wall/mesh"));
        assert_eq!(resolve("mesh#2", &all), Ok("mesh#2"));
        assert_eq!(resolve("door", &all), Ok("door"));
        assert_eq!(short_name("mesh#12"), "mesh");
        assert_eq!(short_name("Roof/#3"), "#3");
        let e = resolve("mesh", &all).unwrap_err();
        assert!(e.starts_with("4 objects are named 'mesh'"), "{e}");
        assert!(e.contains("'House/Roof/mesh'"), "{e}");
        let e = resolve("Roof", &all).unwrap_err();
        assert!(e.starts_with("no object named 'Roof'"), "{e}");
    }

    #[test]
    fn typos_find_their_names_and_strangers_get_the_list() {
        let names = ["cube1", "cube13", "cube3", "cube5", "floor", "wall_left"];
        assert_eq!(near_names("cueb3", names)[0], "cube3");
        assert_eq!(near_names("WALL", names), vec!["wall_left"]);
        let m = no_object_named("cueb3", names);
        assert!(
            m.starts_with("no object named 'cueb3' (did you mean 'cube3'"),
            "{m}"
        );
        let m = no_object_named("nosuch", names);
        assert_eq!(
            m,
            "no object named 'nosuch' (the objects: cube1, cube13, cube3, cube5, floor, wall_left)"
        );
    }
}
