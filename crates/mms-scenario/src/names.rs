//! The names of the core's enums in the scenario format come from their serde derive (one
//! source of truth): [`variants`] asks a unit-variant enum's `Deserialize` impl which names
//! it accepts, and [`parse_name`] turns a name into the value.

use serde::de::{self, Deserialize, Deserializer, IntoDeserializer, Visitor};

/// The error that carries the variant names out of `deserialize_enum`.
#[derive(Debug)]
struct Introspected(&'static [&'static str]);

impl core::fmt::Display for Introspected {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "variants {:?}", self.0)
    }
}

impl std::error::Error for Introspected {}

impl de::Error for Introspected {
    fn custom<T: core::fmt::Display>(_msg: T) -> Self {
        Introspected(&[])
    }
}

/// A deserializer that only answers `deserialize_enum`, with the names it was given.
struct Introspector;

impl<'de> Deserializer<'de> for Introspector {
    type Error = Introspected;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, Introspected> {
        Err(Introspected(&[]))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Introspected> {
        Err(Introspected(variants))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct identifier
        ignored_any
    }
}

/// The names `E` accepts, in declaration order (empty for a type that is not an enum).
pub fn variants<'de, E: Deserialize<'de>>() -> &'static [&'static str] {
    match E::deserialize(Introspector) {
        Err(Introspected(names)) => names,
        Ok(_) => &[],
    }
}

/// The value named `name`, `None` if `E` has no such variant.
pub fn parse_name<'de, E: Deserialize<'de>>(name: &str) -> Option<E> {
    let de: de::value::StrDeserializer<'_, de::value::Error> = name.into_deserializer();
    E::deserialize(de).ok()
}

/// The name of a unit variant as the scenario format writes it.
pub fn name_of<E: serde::Serialize>(value: &E) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// The `type` of an internally tagged value as the scenario format writes it (an arm's
/// `planar2`, a drive's `track`).
pub fn type_of<E: serde::Serialize>(value: &E) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Object(o)) => o
            .get("type")
            .and_then(|t| t.as_str())
            .unwrap_or_default()
            .to_owned(),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mms_core::{Discretization, Integrator, ShapingKind};

    #[test]
    fn names_come_from_the_derive() {
        assert_eq!(
            variants::<Integrator>(),
            ["rk4", "semi-implicit-euler", "euler"]
        );
        assert_eq!(variants::<Discretization>(), ["explicit", "implicit-local"]);
        assert_eq!(variants::<ShapingKind>(), ["linear", "tanh", "sat"]);
        assert_eq!(
            parse_name::<Integrator>("semi-implicit-euler"),
            Some(Integrator::SemiImplicitEuler)
        );
        assert_eq!(parse_name::<Integrator>("rk5"), None);
        assert_eq!(name_of(&Discretization::ImplicitLocal), "implicit-local");
    }
}
