//! Small JSON helpers shared by the reports: vectors as arrays, non-finite numbers as null.

use serde_json::{json, Value};

use crate::math::Vec3;

/// `[x, y, z]`.
pub(super) fn v3(v: &Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// A number, or `null` when it is not finite (JSON has no infinity).
pub(super) fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}
