//! Range sugar for sweep axes: `{ linspace = [first, last, n] }` and `{ start, stop, step }`.

use serde_json::{Map, Value};

/// Most values a range may produce (guards against a step of 1e-300).
const MAX_VALUES: usize = 10_000;

/// Expand a sugar table into its values.
pub fn expand(table: &Map<String, Value>) -> Result<Vec<Value>, String> {
    if let Some(spec) = table.get("linspace") {
        if table.len() > 1 {
            return Err("`linspace` cannot be combined with start/stop/step".into());
        }
        return linspace(spec);
    }
    let get =
        |k: &str| table.get(k).ok_or_else(|| format!("range needs `{k}` (start, stop, step)"));
    range(get("start")?, get("stop")?, get("step")?)
}

/// `[first, last, n]`: n evenly spaced values from first to last inclusive.
fn linspace(spec: &Value) -> Result<Vec<Value>, String> {
    let items = spec.as_array().filter(|a| a.len() == 3);
    let bad = || format!("linspace must be [first, last, n], got {spec}");
    let items = items.ok_or_else(bad)?;
    let (a, b) = (number(&items[0])?, number(&items[1])?);
    let n = items[2].as_u64().filter(|&n| n >= 1).ok_or_else(bad)? as usize;
    if n > MAX_VALUES {
        return Err(format!("linspace asks for {n} values, at most {MAX_VALUES}"));
    }
    let step = if n > 1 { (b - a) / (n - 1) as f64 } else { 0.0 };
    Ok((0..n).map(|i| Value::from(tidy(a + step * i as f64))).collect())
}

/// start, start + step, … up to stop inclusive (within 1e-9 of a step). Integers stay integers.
fn range(start: &Value, stop: &Value, step: &Value) -> Result<Vec<Value>, String> {
    let (a, b, h) = (number(start)?, number(stop)?, number(step)?);
    if !(h > 0.0 && h.is_finite()) || b < a {
        return Err(format!("range needs step > 0 and stop >= start, got {a}, {b}, {h}"));
    }
    let count = ((b - a) / h + 1e-9).floor() + 1.0;
    if count > MAX_VALUES as f64 {
        return Err(format!("range gives {count} values, at most {MAX_VALUES}"));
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

fn number(v: &Value) -> Result<f64, String> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{v} is not a finite number"))
}

/// Round to 12 significant digits so that 0.05 + 6·0.05 is written 0.35, not 0.35000000000000003.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}
