//! A seeded mutator for the shipped file types: structure-aware for TOML
//! (key deletions, type swaps, extreme and non-finite numbers), CSV (cells,
//! columns) and text (URDF numbers, lines), and byte-level for all (flips,
//! truncation, insertions). Every choice comes from one ChaCha stream, so a
//! seed replays the same inputs.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The harness's random stream.
pub type Stream = ChaCha8Rng;

/// A stream for `seed`.
pub fn stream(seed: u64) -> Stream {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Numbers at the edges: zero, signs, the tiny, the huge, the non-finite.
const EXTREME_FLOATS: [f64; 14] = [
    0.0,
    -0.0,
    -1.0,
    1e-300,
    -1e-300,
    1e308,
    -1e308,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e12,
    1e9,
    -1e9,
    0.5,
];

/// Integers at the edges. (None is large and legal in a count that costs
/// time, such as a sweep's range: the harness looks for bad handling, and
/// a legal hour-long sweep would read as a hang.)
const EXTREME_INTS: [i64; 8] = [0, -1, 1, 2, i64::MAX, i64::MIN, 1_000_000_000, 4097];

/// Cell texts for CSV files.
const EXTREME_CELLS: [&str; 14] = [
    "",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-300",
    "0",
    "-0",
    "abc",
    "1e400",
    "\"quoted, with comma\"",
    "99999999999999999999",
];

fn pick<'a, T>(rng: &mut Stream, items: &'a [T]) -> &'a T {
    &items[rng.random_range(0..items.len())]
}

/// One of `items`, at random.
pub fn pick_str<'a>(rng: &mut Stream, items: &[&'a str]) -> &'a str {
    pick::<&str>(rng, items)
}

/// A random value of another kind, or an extreme of the same kind.
fn replacement(rng: &mut Stream, old: &toml::Value) -> toml::Value {
    use toml::Value;
    match rng.random_range(0..10) {
        0..=2 => Value::Float(*pick(rng, &EXTREME_FLOATS)),
        3 => Value::Integer(*pick(rng, &EXTREME_INTS)),
        4..=6 => match old {
            // Gentle scalings reach past the checks into the run itself.
            Value::Float(v) => Value::Float(v * pick(rng, &[2.0, 0.5, 10.0, 0.1, -1.0])),
            Value::Integer(v) => Value::Integer(v.saturating_mul(*pick(rng, &[2, 10, -1, 0]))),
            _ => {
                Value::String(pick(rng, &["", "x", "a,b\nc\"d", "robot", "../nowhere"]).to_string())
            }
        },
        7 => Value::String(pick(rng, &["", "x", "a,b\nc\"d", "nan", "1e999"]).to_string()),
        8 => Value::Boolean(rng.random()),
        _ => Value::Array(match rng.random_range(0..3) {
            0 => vec![],
            1 => vec![Value::Float(f64::NAN)],
            _ => vec![Value::Integer(1); 7],
        }),
    }
}

/// Every path to a leaf of a TOML tree, with the key or index at each step.
fn leaf_paths(v: &toml::Value, at: &mut Vec<Key>, out: &mut Vec<Vec<Key>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, child) in t {
                at.push(Key::Name(k.clone()));
                out.push(at.clone());
                leaf_paths(child, at, out);
                at.pop();
            }
        }
        toml::Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                at.push(Key::Index(i));
                out.push(at.clone());
                leaf_paths(child, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

/// One step of a path in a TOML tree.
#[derive(Debug, Clone)]
enum Key {
    Name(String),
    Index(usize),
}

/// The parent of the node at `path` and the node's key in it.
fn parent<'a>(root: &'a mut toml::Value, path: &[Key]) -> Option<&'a mut toml::Value> {
    let mut at = root;
    for key in path {
        at = match (at, key) {
            (toml::Value::Table(t), Key::Name(k)) => t.get_mut(k)?,
            (toml::Value::Array(a), Key::Index(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(at)
}

/// Mutates a TOML document: 1–3 structured edits, then sometimes a
/// byte-level one. Text that does not parse gets byte-level edits only.
pub fn toml_text(rng: &mut Stream, text: &str) -> String {
    let Ok(table) = text.parse::<toml::Table>() else {
        return bytes_text(rng, text);
    };
    let mut root = toml::Value::Table(table);
    let edits = if chance(rng, 0.6) {
        1
    } else {
        rng.random_range(2..=3)
    };
    for _ in 0..edits {
        let mut paths = Vec::new();
        leaf_paths(&root, &mut Vec::new(), &mut paths);
        if paths.is_empty() {
            break;
        }
        let path = pick(rng, &paths).clone();
        let (last, up) = path.split_last().expect("a path has a key");
        let Some(holder) = parent(&mut root, up) else {
            continue;
        };
        let delete = rng.random_range(0..5) == 0;
        match (holder, last) {
            (toml::Value::Table(t), Key::Name(k)) => {
                if delete {
                    t.remove(k);
                } else if let Some(old) = t.get(k).cloned() {
                    t.insert(k.clone(), replacement(rng, &old));
                }
            }
            (toml::Value::Array(a), Key::Index(i)) => {
                if delete {
                    a.remove(*i);
                } else {
                    a[*i] = replacement(rng, &a[*i]);
                }
            }
            _ => {}
        }
    }
    let out = toml::to_string(&root).unwrap_or_else(|_| text.to_string());
    if rng.random_range(0..6) == 0 {
        bytes_text(rng, &out)
    } else {
        out
    }
}

/// Mutates a CSV file: cells replaced by edge texts, columns dropped or
/// swapped in the header, rows cut short or doubled.
pub fn csv_text(rng: &mut Stream, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return bytes_text(rng, text);
    }
    for _ in 0..rng.random_range(1..=3) {
        let row = rng.random_range(0..lines.len());
        let mut cells: Vec<String> = lines[row].split(',').map(str::to_string).collect();
        match rng.random_range(0..8) {
            0 if row == 0 && cells.len() > 1 => {
                let i = rng.random_range(0..cells.len());
                cells.remove(i);
            }
            1 if row == 0 && cells.len() > 1 => {
                let (i, j) = (
                    rng.random_range(0..cells.len()),
                    rng.random_range(0..cells.len()),
                );
                cells.swap(i, j);
            }
            2 => {
                cells.pop();
            }
            3 => {
                let copy = lines[row].clone();
                lines.insert(row, copy);
            }
            _ => {
                let i = rng.random_range(0..cells.len());
                cells[i] = pick(rng, &EXTREME_CELLS).to_string();
            }
        }
        lines[row] = cells.join(",");
    }
    let out = lines.join("\n") + "\n";
    if rng.random_range(0..5) == 0 {
        bytes_text(rng, &out)
    } else {
        out
    }
}

/// Mutates a text with numbers in it (a URDF): numbers swapped for edge
/// values, lines deleted, and sometimes a byte-level edit.
pub fn numbers_text(rng: &mut Stream, text: &str) -> String {
    let mut out = text.to_string();
    for _ in 0..rng.random_range(1..=3) {
        let starts: Vec<usize> = out
            .char_indices()
            .filter(|&(i, c)| {
                (c.is_ascii_digit() || c == '-')
                    && !out[..i].ends_with(|p: char| p.is_ascii_alphanumeric() || p == '.')
            })
            .map(|(i, _)| i)
            .collect();
        if starts.is_empty() || rng.random_range(0..6) == 0 {
            let lines: Vec<&str> = out.lines().collect();
            let skip = rng.random_range(0..lines.len().max(1));
            out = lines
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != skip)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n");
            continue;
        }
        let start = *pick(rng, &starts);
        let len = out[start..]
            .find(|c: char| !(c.is_ascii_digit() || "-+.eE".contains(c)))
            .unwrap_or(out.len() - start);
        let new = pick(
            rng,
            &[
                "nan", "inf", "-inf", "0", "-1", "1e308", "1e-300", "abc", "",
            ],
        );
        out.replace_range(start..start + len, new);
    }
    if rng.random_range(0..5) == 0 {
        bytes_text(rng, &out)
    } else {
        out
    }
}

/// Byte-level edits of a text, kept as (lossy) UTF-8.
pub fn bytes_text(rng: &mut Stream, text: &str) -> String {
    String::from_utf8_lossy(&bytes(rng, text.as_bytes())).into_owned()
}

/// Byte-level edits: a flipped bit, a cut, an insertion or a deleted span.
pub fn bytes(rng: &mut Stream, data: &[u8]) -> Vec<u8> {
    let mut out = data.to_vec();
    if out.is_empty() {
        return b"\x00".to_vec();
    }
    for _ in 0..rng.random_range(1..=3) {
        let at = rng.random_range(0..out.len().max(1));
        match rng.random_range(0..4) {
            0 => {
                if let Some(b) = out.get_mut(at) {
                    *b ^= 1 << rng.random_range(0..8);
                }
            }
            1 => out.truncate(at),
            2 => {
                let junk: Vec<u8> = (0..rng.random_range(1..16)).map(|_| rng.random()).collect();
                out.splice(at.min(out.len())..at.min(out.len()), junk);
            }
            _ => {
                let end = (at + rng.random_range(1..64)).min(out.len());
                out.drain(at.min(end)..end);
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// Whether to spend this case on `p` of 1.
pub fn chance(rng: &mut Stream, p: f64) -> bool {
    rng.random_bool(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_replays_the_same_mutations() {
        let text = "a = 1\n[b]\nc = [1.0, 2.0]\nd = \"x\"\n";
        let one: Vec<String> = (0..20).map(|s| toml_text(&mut stream(s), text)).collect();
        let two: Vec<String> = (0..20).map(|s| toml_text(&mut stream(s), text)).collect();
        assert_eq!(one, two);
        assert!(one.iter().any(|t| t != text), "mutations change something");
    }
}
