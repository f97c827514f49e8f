//! Range sugar for sweep axes: `{ linspace = [first, last, n] }` and `{ start, stop, step }`.

use super::sweep_error::{SweepError, MAX_SWEEP_VALUES};
use serde_json::{Map, Value};

/// Expand a sugar table into its values.
pub fn expand(table: &Map<String, Value>) -> Result<Vec<Value>, SweepError> {
    if let Some(spec) = table.get("linspace") {
        if table.len() > 1 {
            return Err(SweepError::LinspaceCombined);
        }
        return linspace(spec);
    }
    let get = |key: &'static str| table.get(key).ok_or(SweepError::RangeKey { key });
    range(get("start")?, get("stop")?, get("step")?)
}

/// `[first, last, n]`: n evenly spaced values from first to last inclusive.
fn linspace(spec: &Value) -> Result<Vec<Value>, SweepError> {
    let items = spec.as_array().filter(|a| a.len() == 3);
    let bad = || SweepError::LinspaceShape { spec: spec.clone() };
    let items = items.ok_or_else(bad)?;
    let (a, b) = (number(&items[0])?, number(&items[1])?);
    let n = items[2].as_u64().filter(|&n| n >= 1).ok_or_else(bad)? as usize;
    if n > MAX_SWEEP_VALUES {
        return Err(SweepError::LinspaceCount { count: n });
    }
    let step = if n > 1 { (b - a) / (n - 1) as f64 } else { 0.0 };
    Ok((0..n).map(|i| Value::from(tidy(a + step * i as f64))).collect())
}

/// start, start + step, … up to stop inclusive (within 1e-9 of a step). Integers stay integers.
fn range(start: &Value, stop: &Value, step: &Value) -> Result<Vec<Value>, SweepError> {
    let (a, b, h) = (number(start)?, number(stop)?, number(step)?);
    if !(h > 0.0 && h.is_finite()) || b < a {
        return Err(SweepError::RangeOrder { start: a, stop: b, step: h });
    }
    let count = ((b - a) / h + 1e-9).floor() + 1.0;
    if count > MAX_SWEEP_VALUES as f64 {
        return Err(SweepError::RangeCount { count });
    }
    let ints = [start, stop, step].iter().all(|v| v.is_i64());
    let value = |i: usize| {
        let x = a + h * i as f64;
        if ints {
            Value::from(x.round() as i64)
        } else {
            Value::from(tidy(x))
        }
    };
    Ok((0..count as usize).map(value).collect())
}

fn number(v: &Value) -> Result<f64, SweepError> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| SweepError::NotANumber { value: v.clone() })
}

/// Round to 12 significant digits so that 0.05 + 6·0.05 is written 0.35, not 0.35000000000000003.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Map<String, Value> {
        serde_json::from_str(text).expect("a JSON table")
    }

    /// Bad range sugar is told by its fields: the missing key, the values given, the count.
    #[test]
    fn bad_ranges_carry_their_values() {
        assert!(matches!(
            expand(&table(r#"{"start": 0, "stop": 1}"#)),
            Err(SweepError::RangeKey { key: "step" })
        ));
        match expand(&table(r#"{"start": 1, "stop": 0, "step": 0.5}"#)) {
            Err(SweepError::RangeOrder { start, stop, step }) => {
                assert_eq!([start, stop, step], [1.0, 0.0, 0.5]);
            }
            other => panic!("expected a reversed range, got {other:?}"),
        }
        match expand(&table(r#"{"linspace": [0, 1, 20000]}"#)) {
            Err(SweepError::LinspaceCount { count }) => assert_eq!(count, 20_000),
            other => panic!("expected too many values, got {other:?}"),
        }
        match expand(&table(r#"{"start": 0, "stop": 1, "step": "a"}"#)) {
            Err(SweepError::NotANumber { value }) => assert_eq!(value, Value::from("a")),
            other => panic!("expected a step that is not a number, got {other:?}"),
        }
        let ints = expand(&table(r#"{"start": 1, "stop": 7, "step": 3}"#)).expect("a range");
        assert_eq!(ints, [Value::from(1), Value::from(4), Value::from(7)]);
    }
}
