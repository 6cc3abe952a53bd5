//! Where a field of a scenario is written: the line an error names.

/// The line where `field` (`dt`, `payload[1].frame`, `controllers.ctc.kp`) is written in a
/// scenario's text: its key after the header of its table (the i-th one of an array of tables),
/// or the table's header when the key is not written; `None` if neither is found.
pub(super) fn line_of(text: &str, field: &str) -> Option<usize> {
    let parts: Vec<&str> = field.split('.').collect();
    let (key, tables) = parts.split_last()?;
    let (key, _) = key.split_once('[').unwrap_or((key, ""));
    // The table path with the index of an array-of-tables element, e.g. ("payload", 1).
    let mut want = String::new();
    let mut nth = 0;
    for t in tables {
        let (name, idx) = match t.split_once('[') {
            Some((n, i)) => (n, i.trim_end_matches(']').parse().unwrap_or(0)),
            None => (*t, 0),
        };
        if !want.is_empty() {
            want.push('.');
        }
        want.push_str(name);
        nth = idx;
    }
    let lines: Vec<&str> = text.lines().collect();
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[')
            .then(|| l.trim_matches(['[', ']']).trim().to_string())
    };
    let mut start = 0;
    if !want.is_empty() {
        let mut seen = 0;
        start = lines.iter().position(|l| {
            header(l).is_some_and(|h| h == want) && {
                seen += 1;
                seen > nth
            }
        })? + 1;
    }
    let key_at = lines[start..]
        .iter()
        .take_while(|l| header(l).is_none())
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        });
    let table = if want.is_empty() {
        key.to_string()
    } else {
        format!("{want}.{key}")
    };
    match key_at {
        Some(k) => Some(start + k + 1),
        // The field is itself a table (`[[trajectory]]`): its first header.
        None => lines
            .iter()
            .position(|l| header(l).is_some_and(|h| h == table))
            .map(|k| k + 1)
            .or((start > 0).then_some(start)),
    }
}
