//! Serde helpers for the crate's files: numbers read exactly `N` at a time,
//! and unknown numbers written as null.

use serde::{Deserialize, Deserializer, Serialize};

/// Deserializes exactly `N` numbers (serde's fixed arrays would quietly drop
/// extra ones); used with `#[serde(deserialize_with = "exact")]`.
pub fn exact<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> std::result::Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| serde::de::Error::invalid_length(n, &format!("{N} numbers").as_str()))
}

/// Serialises numbers a report does not know (NaN, as for a goal never
/// started) as null, so no NaN reaches the file and the NaN guard of a
/// report's writer still catches every other.
pub fn unknown_as_null<T, S>(value: &T, serializer: S) -> std::result::Result<S::Ok, S::Error>
where
    T: Serialize,
    S: serde::Serializer,
{
    if crate::base::leaves::first_non_finite(value).is_some() {
        serializer.serialize_none()
    } else {
        value.serialize(serializer)
    }
}
