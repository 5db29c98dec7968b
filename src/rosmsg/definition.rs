//! A message type's full definition text, as rosapi's
//! `topics_and_raw_types` and MCAP's `ros2msg` schemas carry it: the type's
//! own text, then each type it uses after a line of 80 `=` and `MSG: pkg/Name`.

use crate::rosmsg::Flavor;
use crate::rosmsg::schema::{Arity, FieldType, Registry, SchemaError, split_name};

const SEPARATOR: &str =
    "================================================================================";

/// The ROS 1 text of `std_msgs/Header` (ROS 1 headers carry a sequence number).
const ROS1_HEADER: &str = "uint32 seq\ntime stamp\nstring frame_id\n";

/// The full definition of the message `full` (`pkg/msg/Name`) in `flavor`'s
/// dialect.
pub fn full_text(reg: &Registry, full: &str, flavor: Flavor) -> String {
    let mut order = Vec::new();
    dependencies(reg, full, &mut order);
    let mut text = own_text(reg, full, flavor);
    for dep in order.iter().skip(1) {
        if flavor == Flavor::Ros1 && dep.starts_with("builtin_interfaces/") {
            continue;
        }
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text.push_str(SEPARATOR);
        text.push_str("\nMSG: ");
        text.push_str(&Flavor::Ros1.type_name(dep));
        text.push('\n');
        text.push_str(&own_text(reg, dep, flavor));
    }
    text
}

/// `full` and every message type it uses, depth first, each once.
fn dependencies(reg: &Registry, full: &str, order: &mut Vec<String>) {
    if order.iter().any(|d| d == full) {
        return;
    }
    order.push(full.to_string());
    for f in &reg.resolved(full).fields {
        if let FieldType::Message(m) = &f.ty {
            dependencies(reg, m, order);
        }
    }
}

/// One type's text in `flavor`: ROS 1 spells times `time` and `duration`
/// and gives headers a `seq`.
fn own_text(reg: &Registry, full: &str, flavor: Flavor) -> String {
    let text = &reg.resolved(full).text;
    if flavor == Flavor::Ros2 {
        return text.clone();
    }
    if full == "std_msgs/msg/Header" {
        return ROS1_HEADER.to_string();
    }
    text.lines()
        .map(|line| {
            let line = line
                .replace("builtin_interfaces/Time ", "time ")
                .replace("builtin_interfaces/Duration ", "duration ");
            line + "\n"
        })
        .collect()
}

/// The definitions a full text carries (a bag's `ros2msg` schema): `full`
/// (`pkg/msg/Name`) and each type after a `MSG: pkg/Name` line. Every type a
/// field names must be among them.
pub fn parse_full_text(full: &str, text: &str) -> Result<Registry, SchemaError> {
    let bad = |message: String| SchemaError {
        file: full.to_string(),
        line: 1,
        message,
    };
    let path = |name: &str| -> Result<String, SchemaError> {
        let (pkg, short) =
            split_name(name.trim()).ok_or_else(|| bad(format!("bad type name {name:?}")))?;
        Ok(format!("{pkg}/msg/{short}.msg"))
    };
    let mut files = vec![(path(full)?, String::new())];
    for line in text.lines() {
        if line.starts_with("==========") && line.trim_end().chars().all(|c| c == '=') {
            files.push((String::new(), String::new()));
            continue;
        }
        let (name, body) = files.last_mut().expect("the top-level type comes first");
        if name.is_empty() {
            match line.strip_prefix("MSG:") {
                Some(dep) => *name = path(dep)?,
                None if line.trim().is_empty() => {}
                None => return Err(bad(format!("expected a MSG: line, got {line:?}"))),
            }
            continue;
        }
        body.push_str(line);
        body.push('\n');
    }
    let files: Vec<(&str, &str)> = files
        .iter()
        .filter(|(name, _)| !name.is_empty())
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    Registry::from_files(&files)
}

/// Whether `a_name` in `a` and `b_name` in `b` are laid out alike on the
/// wire (the same primitives and arrays in the same order; names and
/// constants aside). `Err` names the first difference, `a`'s type first.
pub fn same_layout(a: &Registry, a_name: &str, b: &Registry, b_name: &str) -> Result<(), String> {
    let (Some(da), Some(db)) = (a.message(a_name), b.message(b_name)) else {
        return Err(format!("{a_name} or {b_name} is not defined"));
    };
    if da.fields.len() != db.fields.len() {
        return Err(format!(
            "{a_name} has {} fields, {b_name} {}",
            da.fields.len(),
            db.fields.len()
        ));
    }
    for (fa, fb) in da.fields.iter().zip(&db.fields) {
        let differ = || {
            Err(format!(
                "{a_name}.{}: {} against {}",
                fa.name,
                spelled(&fa.ty, fa.arity),
                spelled(&fb.ty, fb.arity)
            ))
        };
        let bounded = |x: Arity| match x {
            Arity::Bounded(_) => Arity::Unbounded,
            other => other,
        };
        if bounded(fa.arity) != bounded(fb.arity) {
            return differ();
        }
        match (&fa.ty, &fb.ty) {
            (FieldType::Primitive(pa), FieldType::Primitive(pb)) if pa == pb => {}
            (FieldType::Message(ma), FieldType::Message(mb)) => same_layout(a, ma, b, mb)?,
            _ => return differ(),
        }
    }
    Ok(())
}

/// A field's type as a definition writes it (`float32[]`, `std_msgs/Header`).
fn spelled(ty: &FieldType, arity: Arity) -> String {
    let ty = match ty {
        FieldType::Primitive(p) => p.name().to_string(),
        FieldType::Message(m) => Flavor::Ros1.type_name(m),
    };
    match arity {
        Arity::Single => ty,
        Arity::Unbounded => format!("{ty}[]"),
        Arity::Bounded(n) => format!("{ty}[<={n}]"),
        Arity::Fixed(n) => format!("{ty}[{n}]"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmsg::registry;

    #[test]
    fn laser_scan_lists_header_and_time_once_each() {
        let text = full_text(registry(), "sensor_msgs/msg/LaserScan", Flavor::Ros2);
        assert!(text.starts_with("# A single scan"), "{text}");
        assert_eq!(text.matches("MSG: std_msgs/Header\n").count(), 1);
        assert_eq!(text.matches("MSG: builtin_interfaces/Time\n").count(), 1);
        assert_eq!(text.matches(SEPARATOR).count(), 2);
    }

    #[test]
    fn ros1_text_has_seq_and_primitive_time() {
        let text = full_text(registry(), "nav_msgs/msg/Odometry", Flavor::Ros1);
        assert!(
            text.contains("MSG: std_msgs/Header\nuint32 seq\ntime stamp\n"),
            "{text}"
        );
        assert!(!text.contains("builtin_interfaces"), "{text}");
        let clock = full_text(registry(), "rosgraph_msgs/msg/Clock", Flavor::Ros1);
        assert!(clock.contains("time clock"), "{clock}");
    }

    #[test]
    fn a_full_text_parses_back_into_its_definitions() {
        for name in ["sensor_msgs/msg/LaserScan", "nav_msgs/msg/OccupancyGrid"] {
            let text = full_text(registry(), name, Flavor::Ros2);
            let parsed = parse_full_text(name, &text).unwrap();
            assert_eq!(
                parsed.message(name).unwrap().fields,
                registry().message(name).unwrap().fields
            );
            same_layout(&parsed, name, registry(), name).unwrap();
        }
    }

    #[test]
    fn a_missing_dependency_or_a_different_field_is_named() {
        let text = "std_msgs/Header header\nfloat32[] ranges\n";
        let e = parse_full_text("pkg/msg/Scan", text).unwrap_err();
        assert!(e.message.contains("std_msgs/msg/Header"), "{e}");
        let a = parse_full_text("pkg/msg/A", "float32 x\nint32 y\n").unwrap();
        let b = parse_full_text("pkg/msg/B", "float32 u\nuint32 v\n").unwrap();
        let e = same_layout(&a, "pkg/msg/A", &b, "pkg/msg/B").unwrap_err();
        assert_eq!(e, "pkg/msg/A.y: int32 against uint32");
        let c = parse_full_text("pkg/msg/C", "float32 p\nint32 q\n").unwrap();
        same_layout(&a, "pkg/msg/A", &c, "pkg/msg/C").unwrap();
    }
}
