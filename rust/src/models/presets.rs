//! The shipped presets (`python/motioncore/presets/*.toml`), read at compile time: the one
//! place their numbers are written, read by both faces (the Python package loads the same
//! files). Only the subset of TOML the presets use is read: top-level `key = value` lines
//! and one flat `[params]` table of numbers, booleans, basic strings and (nested) arrays of
//! numbers on one line (the robot presets, whose `[[params.dh]]` tables are read by the
//! Python face only, are not among them).

use super::params::{fill, FromParams, ParamSet, Value};
use crate::error::{Error, Result};

macro_rules! presets {
    ($($name:literal),* $(,)?) => {
        /// `(name, TOML text)` of every shipped preset.
        pub const PRESETS: &[(&str, &str)] = &[
            $( ($name, include_str!(concat!("../../../python/motioncore/presets/", $name, ".toml"))), )*
        ];
    };
}

presets!(
    "aerosonde",
    "auv_example",
    "bmw_320i",
    "bmw_320i_pacejka",
    "crazyflie",
    "ford_escort",
    "ford_escort_pacejka",
    "hummingbird",
    "kuka_youbot",
    "passenger_car",
    "turtlebot3_burger",
    "turtlebot3_waffle",
    "vw_vanagon",
    "vw_vanagon_pacejka",
);

/// A parsed preset: the model kind and its `[params]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// The model kind (`model = "..."`).
    pub model: String,
    /// The `[params]` table, in file order.
    pub params: Vec<(String, Value)>,
}

fn bad(name: &str, line: usize, what: &str) -> Error {
    Error::invalid(
        "preset",
        format!("{name}.toml line {line}: expected {what}"),
    )
}

/// Strip a `#` comment that is not inside a string.
fn strip_comment(line: &str) -> &str {
    let mut in_str = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' => in_str = !in_str,
            '#' if !in_str => return &line[..i],
            _ => {}
        }
    }
    line
}

fn parse_value(name: &str, line: usize, s: &str) -> Result<Value> {
    let s = s.trim();
    if let Some(rest) = s.strip_prefix('"') {
        let body = rest
            .strip_suffix('"')
            .ok_or_else(|| bad(name, line, "a closing quote"))?;
        if body.contains('\\') {
            return Err(bad(name, line, "a string without escapes"));
        }
        return Ok(Value::Name(body.to_string()));
    }
    match s {
        "true" => return Ok(Value::Flag(true)),
        "false" => return Ok(Value::Flag(false)),
        _ => {}
    }
    if s.starts_with('[') {
        if s.matches('[').count() != s.matches(']').count() || !s.ends_with(']') {
            return Err(bad(name, line, "an array on one line"));
        }
        let v = s
            .split(['[', ']', ','])
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .map(|t| num(name, line, t))
            .collect::<Result<Vec<f64>>>()?;
        return Ok(Value::List(v));
    }
    Ok(Value::Num(num(name, line, s)?))
}

fn num(name: &str, line: usize, t: &str) -> Result<f64> {
    t.replace('_', "")
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(name, line, &format!("a finite number, got {t:?}")))
}

/// Parse the preset text `text` of the preset `name`.
pub fn parse(name: &str, text: &str) -> Result<Preset> {
    let mut model = None;
    let mut params = Vec::new();
    let mut in_params = false;
    for (i, raw) in text.lines().enumerate() {
        let line = strip_comment(raw).trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('[') && !line.contains('=') {
            if line != "[params]" || in_params {
                return Err(bad(name, i + 1, "one [params] table"));
            }
            in_params = true;
            continue;
        }
        let (k, v) = line
            .split_once('=')
            .ok_or_else(|| bad(name, i + 1, "key = value"))?;
        let k = k.trim();
        if in_params {
            params.push((k.to_string(), parse_value(name, i + 1, v)?));
        } else if k == "model" {
            match parse_value(name, i + 1, v)? {
                Value::Name(s) => model = Some(s),
                _ => return Err(bad(name, i + 1, "model = \"kind\"")),
            }
        }
    }
    Ok(Preset {
        model: model.ok_or_else(|| bad(name, 0, "a model = \"kind\" line"))?,
        params,
    })
}

/// The shipped preset called `name`.
pub fn preset(name: &str) -> Result<Preset> {
    let (_, text) = PRESETS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        Error::invalid("preset", format!("expected one of {names:?}, got {name:?}"))
    })?;
    parse(name, text)
}

/// The parameters of `P` from the shipped preset `name` over `P`'s defaults (`kind`: the
/// model kind the preset must be of).
pub fn params<P: ParamSet>(kind: &str, name: &str) -> Result<P> {
    let p = preset(name)?;
    if p.model != kind {
        return Err(Error::invalid(
            "preset",
            format!("{name} is a {:?} preset, expected a {kind:?} one", p.model),
        ));
    }
    fill::<P>(kind, p.params)
}

/// The model `M` of the shipped preset `name`.
pub fn model<M: FromParams>(kind: &str, name: &str) -> Result<M> {
    M::from_params(&params::<M::Params>(kind, name)?)
}

/// The number `key` of the shipped preset `name`, for the `Default` of a parameter set whose
/// defaults are a preset. Panics (at the first `default()`, caught by the unit tests) if
/// the shipped file lacks it.
pub(crate) fn number(name: &str, key: &str) -> f64 {
    let p = preset(name).expect("a shipped preset parses");
    match p.params.iter().find(|(k, _)| k == key) {
        Some((_, Value::Num(v))) => *v,
        _ => panic!("preset {name} has no number {key}"),
    }
}

/// The `N` numbers `key` (a flat or nested array) of the shipped preset `name`, as
/// [`number`].
pub(crate) fn numbers<const N: usize>(name: &str, key: &str) -> [f64; N] {
    let p = preset(name).expect("a shipped preset parses");
    match p.params.iter().find(|(k, _)| k == key) {
        Some((_, Value::List(v))) if v.len() == N => {
            let mut out = [0.0; N];
            out.copy_from_slice(v);
            out
        }
        _ => panic!("preset {name} has no {N} numbers {key}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_preset_parses() {
        for (name, text) in PRESETS {
            let p = parse(name, text).unwrap();
            assert!(!p.params.is_empty() || p.model == "unicycle", "{name}");
        }
        let cf = preset("crazyflie").unwrap();
        assert_eq!(cf.model, "quadrotor");
        let j = cf.params.iter().find(|(k, _)| k == "inertia").unwrap();
        assert_eq!(
            j.1,
            Value::List(vec![
                1.43e-5, 0.0, 0.0, 0.0, 1.43e-5, 0.0, 0.0, 0.0, 2.89e-5
            ])
        );
    }

    #[test]
    fn malformed_lines_are_errors() {
        assert!(parse("x", "model = \"a\"\n[params]\nm = [1, 2\n").is_err());
        assert!(parse("x", "model = \"a\"\n[params]\nm = 1.0.0\n").is_err());
        assert!(parse("x", "[params]\nm = 1\n").is_err());
        assert!(preset("nope").is_err());
    }
}
