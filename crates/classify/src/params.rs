//! The stored form of a fitted model: named arrays of plain numbers.
//!
//! Every fitted classifier (and the network) can be written to [`Params`] and rebuilt from them,
//! so that a model file needs no knowledge of each classifier and no classifier knows the file:
//! `hpl_reader` writes these arrays as the tensors of its model file. Rebuilding checks every
//! name, element type and shape, and the values that index something (a tree's children, a
//! class), so a damaged array is refused with its name rather than trusted.

use std::collections::BTreeMap;
use std::fmt;

/// The numbers of one array, by element type.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// 64-bit floats.
    F64(Vec<f64>),
    /// 32-bit floats.
    F32(Vec<f32>),
    /// Unsigned 32-bit integers.
    U32(Vec<u32>),
    /// Unsigned 16-bit integers.
    U16(Vec<u16>),
}

impl Values {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::F32(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::U16(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes of one value.
    pub fn element_size(&self) -> usize {
        match self {
            Values::F64(_) => 8,
            Values::F32(_) | Values::U32(_) => 4,
            Values::U16(_) => 2,
        }
    }

    /// The element type's name, as in messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "f64",
            Values::F32(_) => "f32",
            Values::U32(_) => "u32",
            Values::U16(_) => "u16",
        }
    }
}

/// One array: its shape (row-major) and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Length along each axis; the values are `shape.iter().product()` long.
    pub shape: Vec<usize>,
    /// The values, row-major.
    pub values: Values,
}

/// Why stored parameters cannot be rebuilt into a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// An array the model needs is not there.
    #[error("array `{0}` is missing")]
    Missing(String),
    /// An array has another element type.
    #[error("array `{name}` holds {found} values, expected {expected}")]
    Type {
        /// The array.
        name: String,
        /// Its element type.
        found: &'static str,
        /// The type the model needs.
        expected: &'static str,
    },
    /// An array has another shape.
    #[error("array `{name}` has shape {found:?}, expected {expected}")]
    Shape {
        /// The array.
        name: String,
        /// Its shape.
        found: Vec<usize>,
        /// The shape the model needs, `_` for any length.
        expected: String,
    },
    /// The values do not make a model (an index out of range, a tree that is not a tree).
    #[error("array `{name}`: {reason}")]
    Invalid {
        /// The array.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// An array that no part of the model reads.
    #[error("array `{0}` belongs to no part of the model")]
    Unexpected(String),
}

/// Named arrays, in name order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params {
    arrays: BTreeMap<String, Array>,
}

/// Expected shape in messages: fixed lengths, `_` for any.
struct ShapeText<'a>(&'a [Option<usize>]);

impl fmt::Display for ShapeText<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            match d {
                Some(n) => write!(f, "{n}")?,
                None => f.write_str("_")?,
            }
        }
        f.write_str("]")
    }
}

/// Whether `v` is a whole number that a `u16` holds exactly (not `-0.0`).
fn fits_u16(v: f32) -> bool {
    (v as u16 as f32).to_bits() == v.to_bits()
}

impl Params {
    /// No arrays.
    pub fn new() -> Params {
        Params::default()
    }

    /// Adds an array.
    ///
    /// # Panics
    /// If the values are not `shape`'s product long, or the name is taken: both are mistakes
    /// of the code that writes a model, not of a file.
    pub fn insert(&mut self, name: impl Into<String>, shape: Vec<usize>, values: Values) {
        let name = name.into();
        assert_eq!(
            shape.iter().product::<usize>(),
            values.len(),
            "array `{name}`: shape {shape:?} does not match {} values",
            values.len()
        );
        let old = self.arrays.insert(name.clone(), Array { shape, values });
        assert!(old.is_none(), "array `{name}` written twice");
    }

    /// Adds an array of 64-bit floats.
    pub fn put_f64(&mut self, name: impl Into<String>, shape: Vec<usize>, values: Vec<f64>) {
        self.insert(name, shape, Values::F64(values));
    }

    /// Adds an array of 32-bit floats; when every value is a whole number from 0 to 65535 (a
    /// tree leaf's class counts), it is kept as `u16`, which [`Params::take_f32`] turns back
    /// into the same floats.
    pub fn put_f32(&mut self, name: impl Into<String>, shape: Vec<usize>, values: Vec<f32>) {
        let values = if !values.is_empty() && values.iter().all(|&v| fits_u16(v)) {
            Values::U16(values.into_iter().map(|v| v as u16).collect())
        } else {
            Values::F32(values)
        };
        self.insert(name, shape, values);
    }

    /// Adds an array of unsigned 32-bit integers.
    pub fn put_u32(&mut self, name: impl Into<String>, shape: Vec<usize>, values: Vec<u32>) {
        self.insert(name, shape, Values::U32(values));
    }

    /// Adds an array of unsigned 16-bit integers.
    pub fn put_u16(&mut self, name: impl Into<String>, shape: Vec<usize>, values: Vec<u16>) {
        self.insert(name, shape, Values::U16(values));
    }

    /// The arrays, in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Array)> {
        self.arrays.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// Number of arrays.
    pub fn len(&self) -> usize {
        self.arrays.len()
    }

    /// Whether there are no arrays.
    pub fn is_empty(&self) -> bool {
        self.arrays.is_empty()
    }

    /// Whether an array of that name is there.
    pub fn contains(&self, name: &str) -> bool {
        self.arrays.contains_key(name)
    }

    /// Takes the array `name` out, checking its shape against `shape` (`None`: any length on
    /// that axis).
    pub fn take(&mut self, name: &str, shape: &[Option<usize>]) -> Result<Array, ParamError> {
        let array = self
            .arrays
            .remove(name)
            .ok_or_else(|| ParamError::Missing(name.to_string()))?;
        let fits = array.shape.len() == shape.len()
            && array
                .shape
                .iter()
                .zip(shape)
                .all(|(&n, want)| want.is_none_or(|w| w == n));
        if !fits {
            return Err(ParamError::Shape {
                name: name.to_string(),
                found: array.shape,
                expected: ShapeText(shape).to_string(),
            });
        }
        Ok(array)
    }

    fn wrong_type(name: &str, values: &Values, expected: &'static str) -> ParamError {
        ParamError::Type {
            name: name.to_string(),
            found: values.type_name(),
            expected,
        }
    }

    /// Takes an array of 64-bit floats (see [`Params::take`]): its shape and values.
    pub fn take_f64(
        &mut self,
        name: &str,
        shape: &[Option<usize>],
    ) -> Result<(Vec<usize>, Vec<f64>), ParamError> {
        let a = self.take(name, shape)?;
        match a.values {
            Values::F64(v) => Ok((a.shape, v)),
            other => Err(Self::wrong_type(name, &other, "f64")),
        }
    }

    /// Takes an array of 32-bit floats, stored as `f32` or as whole numbers in `u16`.
    pub fn take_f32(
        &mut self,
        name: &str,
        shape: &[Option<usize>],
    ) -> Result<(Vec<usize>, Vec<f32>), ParamError> {
        let a = self.take(name, shape)?;
        match a.values {
            Values::F32(v) => Ok((a.shape, v)),
            Values::U16(v) => Ok((a.shape, v.into_iter().map(f32::from).collect())),
            other => Err(Self::wrong_type(name, &other, "f32")),
        }
    }

    /// Takes an array of unsigned 32-bit integers.
    pub fn take_u32(
        &mut self,
        name: &str,
        shape: &[Option<usize>],
    ) -> Result<(Vec<usize>, Vec<u32>), ParamError> {
        let a = self.take(name, shape)?;
        match a.values {
            Values::U32(v) => Ok((a.shape, v)),
            other => Err(Self::wrong_type(name, &other, "u32")),
        }
    }

    /// Takes an array of unsigned 16-bit integers.
    pub fn take_u16(
        &mut self,
        name: &str,
        shape: &[Option<usize>],
    ) -> Result<(Vec<usize>, Vec<u16>), ParamError> {
        let a = self.take(name, shape)?;
        match a.values {
            Values::U16(v) => Ok((a.shape, v)),
            other => Err(Self::wrong_type(name, &other, "u16")),
        }
    }

    /// Takes a one-value array of a 64-bit float.
    pub fn take_scalar(&mut self, name: &str) -> Result<f64, ParamError> {
        Ok(self.take_f64(name, &[Some(1)])?.1[0])
    }

    /// Takes a set of classes stored as one flag (0 or 1) per class.
    pub fn take_flags<const N: usize>(&mut self, name: &str) -> Result<[bool; N], ParamError> {
        let (_, v) = self.take_u16(name, &[Some(N)])?;
        let mut flags = [false; N];
        for (f, &v) in flags.iter_mut().zip(&v) {
            *f = match v {
                0 => false,
                1 => true,
                _ => return Err(invalid(name, format!("flag {v} is neither 0 nor 1"))),
            };
        }
        Ok(flags)
    }

    /// Adds a set of classes as one flag (0 or 1) per class.
    pub fn put_flags(&mut self, name: impl Into<String>, flags: &[bool]) {
        self.put_u16(
            name,
            vec![flags.len()],
            flags.iter().map(|&f| u16::from(f)).collect(),
        );
    }

    /// Checks that every array has been taken: an array left over belongs to no part of the
    /// model, which a damaged or foreign file would show.
    pub fn finish(self) -> Result<(), ParamError> {
        match self.arrays.into_keys().next() {
            Some(name) => Err(ParamError::Unexpected(name)),
            None => Ok(()),
        }
    }
}

/// A [`ParamError::Invalid`] for the array `name`.
pub(crate) fn invalid(name: &str, reason: impl Into<String>) -> ParamError {
    ParamError::Invalid {
        name: name.to_string(),
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_counts_are_kept_as_u16_and_come_back_the_same() {
        let mut p = Params::new();
        p.put_f32("counts", vec![2, 2], vec![0.0, 3.0, 65535.0, 7.0]);
        p.put_f32("weights", vec![3], vec![0.5, 1.0, 2.0]);
        p.put_f32("negative_zero", vec![1], vec![-0.0]);
        p.put_f32("too_big", vec![1], vec![65536.0]);
        let types: Vec<&str> = p.iter().map(|(_, a)| a.values.type_name()).collect();
        assert_eq!(types, ["u16", "f32", "f32", "f32"]);
        let (shape, counts) = p.take_f32("counts", &[Some(2), None]).unwrap();
        assert_eq!((shape, counts), (vec![2, 2], vec![0.0, 3.0, 65535.0, 7.0]));
        let (_, z) = p.take_f32("negative_zero", &[Some(1)]).unwrap();
        assert_eq!(z[0].to_bits(), (-0.0f32).to_bits());
    }

    #[test]
    fn names_shapes_types_and_leftovers_are_checked() {
        let mut p = Params::new();
        p.put_f64("a", vec![2, 3], vec![0.0; 6]);
        p.put_u32("b", vec![4], vec![1; 4]);
        p.put_u16("flags", vec![3], vec![0, 1, 2]);
        p.put_u16("extra", vec![1], vec![0]);
        let err = p.take_f64("a", &[Some(3), None]).unwrap_err();
        assert!(err.to_string().contains("expected [3, _]"), "{err}");
        let err = p.take_f64("b", &[None]).unwrap_err();
        assert!(
            err.to_string().contains("holds u32 values, expected f64"),
            "{err}"
        );
        assert_eq!(
            p.take_f64("nope", &[None]).unwrap_err(),
            ParamError::Missing("nope".into())
        );
        let err = p.take_flags::<3>("flags").unwrap_err();
        assert!(err.to_string().contains("neither 0 nor 1"), "{err}");
        assert_eq!(p.finish(), Err(ParamError::Unexpected("extra".into())));
    }

    #[test]
    #[should_panic(expected = "does not match")]
    fn a_shape_that_does_not_fit_the_values_is_a_bug() {
        Params::new().put_f64("a", vec![2, 2], vec![0.0; 3]);
    }
}
