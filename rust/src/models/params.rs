//! Model parameters: each model's parameters as one struct whose `Default` holds the
//! published defaults (cited on the struct), and the model's constructor from it
//! ([`FromParams`]), which holds the validity rules. The bindings fill a default struct by
//! name through [`ParamSet::fields`] and report the defaults from the same table, so that
//! each default and each rule is written once, here and in the model's own file.

use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// A mutable view of one parameter, by its type.
#[derive(Debug)]
pub enum Field<'a> {
    /// A number.
    Num(&'a mut f64),
    /// An optional number (`None`: not given, the model decides).
    OptNum(&'a mut Option<f64>),
    /// A flag.
    Flag(&'a mut bool),
    /// A name (one of a few words, checked by the constructor).
    Name(&'a mut String),
    /// An optional name (`None`: not given).
    OptName(&'a mut Option<String>),
    /// A fixed number of numbers (its length is the slice's).
    Nums(&'a mut [f64]),
    /// Any number of numbers (the length is checked by the constructor).
    List(&'a mut Vec<f64>),
    /// An optional sequence of numbers (the length is checked by the constructor).
    OptList(&'a mut Option<Vec<f64>>),
    /// An optional matrix, given as rows of equal length (its shape is checked by the
    /// constructor).
    Matrix(&'a mut Option<DMatrix<f64>>),
}

/// The [`Field`] view of a parameter's Rust type.
pub trait AsField {
    /// This value as a [`Field`].
    fn as_field(&mut self) -> Field<'_>;
}

impl AsField for f64 {
    fn as_field(&mut self) -> Field<'_> {
        Field::Num(self)
    }
}
impl AsField for Option<f64> {
    fn as_field(&mut self) -> Field<'_> {
        Field::OptNum(self)
    }
}
impl AsField for bool {
    fn as_field(&mut self) -> Field<'_> {
        Field::Flag(self)
    }
}
impl AsField for String {
    fn as_field(&mut self) -> Field<'_> {
        Field::Name(self)
    }
}
impl AsField for Option<String> {
    fn as_field(&mut self) -> Field<'_> {
        Field::OptName(self)
    }
}
impl AsField for Option<DMatrix<f64>> {
    fn as_field(&mut self) -> Field<'_> {
        Field::Matrix(self)
    }
}
impl<const N: usize> AsField for [f64; N] {
    fn as_field(&mut self) -> Field<'_> {
        Field::Nums(self)
    }
}
impl AsField for Vec<f64> {
    fn as_field(&mut self) -> Field<'_> {
        Field::List(self)
    }
}
impl AsField for Option<Vec<f64>> {
    fn as_field(&mut self) -> Field<'_> {
        Field::OptList(self)
    }
}

/// A model's parameter set: a struct with `Default` (the documented defaults) whose fields
/// can be visited by name.
pub trait ParamSet: Default {
    /// Every parameter as `(name, field)`, in the order of the documentation.
    fn fields(&mut self) -> Vec<(&'static str, Field<'_>)>;
}

/// A model built from its parameter set; the constructor holds the validity rules.
pub trait FromParams: Sized {
    /// The parameter set.
    type Params: ParamSet;
    /// The model of these parameters, or the first rule they break.
    fn from_params(p: &Self::Params) -> Result<Self>;
}

/// The empty parameter set (models without parameters).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoParams;

impl ParamSet for NoParams {
    fn fields(&mut self) -> Vec<(&'static str, Field<'_>)> {
        Vec::new()
    }
}

/// `param_set! { /// doc  pub struct Name { /// doc  pub field: Type = default, ... } }`:
/// the struct, its `Default` and its [`ParamSet`] table from one list.
macro_rules! param_set {
    (
        $(#[$m:meta])*
        pub struct $name:ident {
            $( $(#[$fm:meta])* pub $field:ident : $ty:ty = $def:expr ),* $(,)?
        }
    ) => {
        $(#[$m])*
        #[derive(Clone, Debug, PartialEq)]
        #[allow(non_snake_case)]
        pub struct $name {
            $( $(#[$fm])* pub $field: $ty, )*
        }
        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $def, )* }
            }
        }
        impl $crate::models::params::ParamSet for $name {
            fn fields(&mut self) -> Vec<(&'static str, $crate::models::params::Field<'_>)> {
                #[allow(unused_imports)]
                use $crate::models::params::AsField;
                vec![ $( (stringify!($field), self.$field.as_field()), )* ]
            }
        }
    };
}
pub(crate) use param_set;

/// A parameter value as it comes from outside (a Python dict, a TOML preset).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A flag.
    Flag(bool),
    /// A word.
    Name(String),
    /// Numbers.
    List(Vec<f64>),
    /// Rows of numbers (a nested list): a matrix for a [`Field::Matrix`], else read
    /// flattened row by row.
    Rows(Vec<Vec<f64>>),
}

impl Value {
    fn what(&self) -> String {
        match self {
            Value::Num(v) => format!("the number {v}"),
            Value::Flag(b) => format!("the bool {b}"),
            Value::Name(s) => format!("the string {s:?}"),
            Value::List(v) => format!("a list of {} numbers", v.len()),
            Value::Rows(r) => format!("a list of {} rows", r.len()),
        }
    }
}

impl Field<'_> {
    /// What this field holds, for messages.
    fn expected(&self) -> String {
        match self {
            Field::Num(_) | Field::OptNum(_) => "a number".into(),
            Field::Flag(_) => "a bool".into(),
            Field::Name(_) | Field::OptName(_) => "a string".into(),
            Field::Nums(s) => format!("{} numbers", s.len()),
            Field::List(_) | Field::OptList(_) => "a sequence of numbers".into(),
            Field::Matrix(_) => "a matrix (a list of rows of numbers)".into(),
        }
    }

    /// The field's value (`None`: an optional field not given).
    pub fn value(&self) -> Option<Value> {
        match self {
            Field::Num(v) => Some(Value::Num(**v)),
            Field::OptNum(v) => v.map(Value::Num),
            Field::Flag(b) => Some(Value::Flag(**b)),
            Field::Name(s) => Some(Value::Name(s.to_string())),
            Field::Nums(v) => Some(Value::List(v.to_vec())),
            Field::List(v) => Some(Value::List(v.to_vec())),
            Field::OptList(v) => v.as_ref().map(|v| Value::List(v.clone())),
            Field::OptName(s) => s.as_ref().map(|s| Value::Name(s.clone())),
            Field::Matrix(m) => m
                .as_ref()
                .map(|m| Value::Rows(m.row_iter().map(|r| r.iter().copied().collect()).collect())),
        }
    }

    /// Set the field to `v`, or say why it does not fit (`kind` and `name` for messages).
    fn set(self, kind: &str, name: &str, v: Value) -> Result<()> {
        let mismatch = |f: &Field<'_>, v: &Value| Error::Type {
            arg: name.to_string(),
            expected: format!("{} (a parameter of {kind})", f.expected()),
            got: v.what(),
        };
        let v = match (&self, v) {
            (Field::Matrix(_), v) => v,
            (_, Value::Rows(rows)) => Value::List(rows.concat()),
            (_, v) => v,
        };
        match (self, v) {
            (Field::Num(r), Value::Num(x)) => *r = x,
            (Field::OptName(r), Value::Name(s)) => *r = Some(s),
            (Field::Matrix(r), Value::Rows(rows)) => *r = Some(matrix(name, &rows)?),
            (Field::OptNum(r), Value::Num(x)) => *r = Some(x),
            (Field::Flag(r), Value::Flag(b)) => *r = b,
            (Field::Name(r), Value::Name(s)) => *r = s,
            (Field::Nums(r), Value::List(x)) => {
                if x.len() != r.len() {
                    return Err(Error::shape(
                        name,
                        format!("{} numbers", r.len()),
                        format!("{}", x.len()),
                    ));
                }
                r.copy_from_slice(&x);
            }
            (Field::List(r), Value::List(x)) => *r = x,
            (Field::OptList(r), Value::List(x)) => *r = Some(x),
            (f, v) => return Err(mismatch(&f, &v)),
        }
        Ok(())
    }
}

/// Rows of equal length as a matrix (`name` for the error).
fn matrix(name: &str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>> {
    let cols = rows.first().map_or(0, Vec::len);
    if let Some(r) = rows.iter().position(|r| r.len() != cols) {
        return Err(Error::shape(
            name,
            format!("a matrix (rows of {cols} numbers like row 0)"),
            format!("row {r} of {} numbers", rows[r].len()),
        ));
    }
    Ok(DMatrix::from_row_iterator(
        rows.len(),
        cols,
        rows.iter().flatten().copied(),
    ))
}

/// The names of a parameter set, in order.
pub fn names<P: ParamSet>() -> Vec<&'static str> {
    P::default().fields().into_iter().map(|(n, _)| n).collect()
}

/// `(name, default)` of every parameter of `P` (`None`: optional, no default).
pub fn defaults<P: ParamSet>() -> Vec<(&'static str, Option<Value>)> {
    P::default()
        .fields()
        .into_iter()
        .map(|(n, f)| (n, f.value()))
        .collect()
}

/// The parameter set `P` with its defaults replaced by `given` (by name); an unknown name
/// or a value of the wrong type is an error naming it (`kind` names the model in messages).
pub fn fill<P: ParamSet>(kind: &str, given: Vec<(String, Value)>) -> Result<P> {
    let mut p = P::default();
    {
        let mut fields = p.fields();
        let known: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
        for (k, v) in given {
            let Some(i) = fields.iter().position(|(n, _)| *n == k) else {
                return Err(Error::invalid(
                    k.clone(),
                    format!("unknown parameter of {kind}; expected some of {known:?}"),
                ));
            };
            let (n, f) = fields.swap_remove(i);
            f.set(kind, n, v)?;
        }
    }
    Ok(p)
}

/// The model `M` of the parameters `given` (by name) over its defaults.
pub fn build<M: FromParams>(kind: &str, given: Vec<(String, Value)>) -> Result<M> {
    M::from_params(&fill::<M::Params>(kind, given)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::*;

    fn builds<M: FromParams>() -> M {
        M::from_params(&M::Params::default()).expect("the defaults are valid")
    }

    #[test]
    fn every_default_builds_its_model() {
        builds::<Unicycle>();
        builds::<DiffDrive>();
        builds::<Bicycle>();
        builds::<BicycleSteered>();
        builds::<Omni3>();
        builds::<Mecanum>();
        builds::<Pendulum>();
        builds::<crate::linear::Auv>();
        builds::<crate::linear::LinearSystem>();
        builds::<RigidBody>();
        builds::<Quadrotor>();
        builds::<FixedWing>();
        builds::<DiffDriveDynamics>();
        builds::<KinematicSingleTrack>();
        builds::<SkidSteer>();
        // CommonRoad vehicle 1 is the default car: the preset and the defaults agree.
        assert_eq!(
            builds::<SingleTrack>(),
            SingleTrack::commonroad("ford_escort").unwrap()
        );
        assert_eq!(
            builds::<SingleTrackPacejka>(),
            SingleTrackPacejka::commonroad("ford_escort").unwrap()
        );
        let d = builds::<DiffDrive>();
        assert_eq!((d.wheel_radius, d.track()), (0.033, 0.160));
    }

    #[test]
    fn fill_names_the_bad_parameter() {
        let e = fill::<planar::diff_drive::DiffDriveParams>(
            "diff_drive",
            vec![("wheel_radius".into(), Value::Name("big".into()))],
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("wheel_radius: expected a number"),
            "{e}"
        );
        let e = fill::<planar::diff_drive::DiffDriveParams>(
            "diff_drive",
            vec![("radius".into(), Value::Num(1.0))],
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown parameter"), "{e}");
        let e = fill::<aerial::rigid_body::RigidBodyParams>(
            "rigid_body",
            vec![("inertia".into(), Value::List(vec![1.0; 4]))],
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "inertia: expected 9 numbers, got 4");
        let p = fill::<planar::diff_drive::DiffDriveParams>(
            "diff_drive",
            vec![("half_track".into(), Value::Num(0.2))],
        )
        .unwrap();
        assert_eq!(p.half_track, Some(0.2));
        assert_eq!(
            super::names::<planar::diff_drive::DiffDriveParams>()[0],
            "wheel_radius"
        );
    }
}
