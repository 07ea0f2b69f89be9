//! Arguments that name themselves when they are wrong: `runs=-5` is `ValueError: runs:
//! expected an integer >= 1, got -5` (a plain `u64` argument raised a bare `OverflowError`),
//! `runs=True` is refused instead of read as 1, and `overrides` takes one string as well as a
//! list.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBool;
use std::marker::PhantomData;

/// The name and least value of an integer argument.
pub(crate) trait IntArg {
    /// The argument's name, as the signature spells it.
    const NAME: &'static str;
    /// The least value it takes.
    const MIN: u64;
}

/// An integer argument ≥ `A::MIN`: a Python int or anything with `__index__` (a NumPy
/// integer), not a bool. A value out of range is a `ValueError`, anything else a
/// `TypeError`, each naming the argument.
#[derive(Debug)]
pub(crate) struct Natural<A>(u64, PhantomData<A>);

impl<A> Natural<A> {
    /// 0, a default.
    pub(crate) const ZERO: Self = Natural(0, PhantomData);
    /// 1, a default.
    pub(crate) const ONE: Self = Natural(1, PhantomData);

    /// The value.
    pub(crate) fn get(&self) -> u64 {
        self.0
    }

    /// The value as a count or index in memory (saturating on a 32-bit machine, where
    /// anything that large is out of range anyway).
    pub(crate) fn count(&self) -> usize {
        usize::try_from(self.0).unwrap_or(usize::MAX)
    }
}

/// The value of an optional [`Natural`] argument.
pub(crate) fn opt<A>(arg: Option<Natural<A>>) -> Option<u64> {
    arg.map(|a| a.0)
}

impl<'a, 'py, A: IntArg> FromPyObject<'a, 'py> for Natural<A> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let expected = format!("{}: expected an integer >= {}", A::NAME, A::MIN);
        if obj.cast::<PyBool>().is_ok() {
            return Err(PyTypeError::new_err(format!("{expected}, got a bool")));
        }
        let Ok(value) = obj.extract::<i128>() else {
            let kind = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            return Err(PyTypeError::new_err(format!("{expected}, got a {kind}")));
        };
        match u64::try_from(value) {
            Ok(v) if v >= A::MIN => Ok(Natural(v, PhantomData)),
            _ => Err(PyValueError::new_err(format!("{expected}, got {value}"))),
        }
    }
}

macro_rules! int_args {
    ($($marker:ident = $name:literal >= $min:literal;)*) => {
        $(
            #[doc = concat!("The argument `", $name, "` (>= ", $min, ").")]
            #[derive(Debug)]
            pub(crate) struct $marker;
            impl IntArg for $marker {
                const NAME: &'static str = $name;
                const MIN: u64 = $min;
            }
        )*
    };
}

int_args! {
    Runs = "runs" >= 1;
    Seed = "seed" >= 0;
    Run = "run" >= 0;
    Periods = "n" >= 0;
    K = "k" >= 0;
    Every = "every" >= 1;
    Threads = "threads" >= 1;
    Start = "start" >= 0;
    Stop = "stop" >= 0;
    Interval = "interval" >= 0;
}

/// `overrides`: one `"path=value"` string or a sequence of them (a plain `Vec<String>`
/// argument refused a single string with "Can't extract str to Vec").
#[derive(Debug)]
pub(crate) struct Overrides(pub(crate) Vec<String>);

impl Overrides {
    /// No overrides, the default.
    pub(crate) const NONE: Self = Overrides(Vec::new());
}

impl<'a, 'py> FromPyObject<'a, 'py> for Overrides {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(one) = obj.extract::<String>() {
            return Ok(Overrides(vec![one]));
        }
        obj.extract::<Vec<String>>().map(Overrides).map_err(|_| {
            let kind = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            PyTypeError::new_err(format!(
                "overrides: expected a string \"path=value\" or a list of them, got a {kind}"
            ))
        })
    }
}
