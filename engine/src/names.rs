//! Names a user typed that match nothing: the near ones to suggest in the message.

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
