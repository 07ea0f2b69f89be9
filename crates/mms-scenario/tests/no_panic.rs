//! No input makes the loader panic: mutated and truncated versions of `paper.json` (ranges
//! deleted, characters flipped, numbers replaced by extreme values, strings or null, keys
//! dropped), random overrides and random JSON values all give `Ok` or `Err`. What loads also
//! derives its facts, builds, and round-trips.

use mms_scenario::Scenario;
use proptest::prelude::*;
use serde_json::Value;

const PAPER: &str = mms_scenario::PAPER_JSON;

/// Whatever loaded must be usable without panicking.
fn exercise(result: Result<Scenario, mms_scenario::ScenarioError>) -> Result<(), TestCaseError> {
    match result {
        Err(e) => {
            let message = e.to_string();
            prop_assert!(!message.is_empty());
        }
        Ok(s) => {
            let _ = s.facts();
            let _ = s.warnings();
            let x = s.initial_state(1, 0);
            let _ = s.estimator_bound(&x.a);
            let substeps = s.simulation.substeps;
            let experiment = mms_experiment::Experiment::new(s.clone()).unwrap();
            let mut sim = experiment.start(&x, 1, 0);
            // One period (unless a mutation asked for millions of plant sub-steps).
            if substeps <= 1000 {
                let _ = sim.step();
            }
            let again = Scenario::from_value(s.to_value());
            prop_assert_eq!(again.ok(), Some(s));
        }
    }
    Ok(())
}

/// Byte offsets of the numbers in the text (start, end).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let in_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.');
        if starts && !in_word {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

const REPLACEMENTS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-308",
    "0",
    "-0",
    "0.0",
    "-1",
    "1.5",
    "null",
    "\"x\"",
    "true",
    "[]",
    "{}",
    "[1, 2, 3]",
    "18446744073709551615",
    "-9223372036854775808",
    "4294967296",
    "16777217",
    "1e400",
    "9007199254740993",
    "100000000",
    "1e15",
    "2.5e-320",
];

/// Every JSON pointer to an object key in `v`.
fn key_pointers(v: &Value, here: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let p = format!("{here}/{k}");
                out.push(p.clone());
                key_pointers(x, p, out);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                key_pointers(x, format!("{here}/{i}"), out);
            }
        }
        _ => {}
    }
}

fn remove_pointer(v: &mut Value, pointer: &str) {
    if let Some((parent, key)) = pointer.rsplit_once('/')
        && let Some(Value::Object(map)) = v.pointer_mut(parent)
    {
        map.remove(key);
    }
}

fn arbitrary_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        any::<f64>()
            .prop_map(|x| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)),
        "[a-z]{0,6}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 32, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map("[a-z]{1,6}", inner, 0..6)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn truncated(len in 0..PAPER.len()) {
        exercise(Scenario::from_json(&PAPER[..len]))?;
    }

    #[test]
    fn range_deleted(start in 0..PAPER.len(), len in 1usize..200) {
        let end = (start + len).min(PAPER.len());
        let text = format!("{}{}", &PAPER[..start], &PAPER[end..]);
        exercise(Scenario::from_json(&text))?;
    }

    #[test]
    fn characters_flipped(flips in prop::collection::vec((0..PAPER.len(), any::<u8>()), 1..6)) {
        let mut bytes = PAPER.as_bytes().to_vec();
        for (at, b) in flips {
            bytes[at] = b;
        }
        exercise(Scenario::from_json(&String::from_utf8_lossy(&bytes)))?;
    }

    #[test]
    fn numbers_replaced(picks in prop::collection::vec((any::<prop::sample::Index>(), 0..REPLACEMENTS.len()), 1..4)) {
        let spans = numbers(PAPER);
        let mut chosen: Vec<((usize, usize), &str)> = picks.iter().map(|(i, r)| (*i.get(&spans), REPLACEMENTS[*r])).collect();
        chosen.sort_by_key(|c| core::cmp::Reverse(c.0.0));
        chosen.dedup_by_key(|c| c.0);
        let mut text = PAPER.to_owned();
        for ((start, end), with) in chosen {
            text.replace_range(start..end, with);
        }
        exercise(Scenario::from_json(&text))?;
    }

    #[test]
    fn keys_dropped(picks in prop::collection::vec(any::<prop::sample::Index>(), 1..4)) {
        let mut v: Value = serde_json::from_str(PAPER).expect("parses");
        for pick in picks {
            let mut pointers = Vec::new();
            key_pointers(&v, String::new(), &mut pointers);
            if pointers.is_empty() {
                break;
            }
            let p: &String = pick.get(&pointers);
            remove_pointer(&mut v, p);
        }
        exercise(Scenario::from_json(&v.to_string()))?;
        exercise(Scenario::from_value(v))?;
    }

    #[test]
    fn values_replaced(pick in any::<prop::sample::Index>(), with in arbitrary_json()) {
        let mut v: Value = serde_json::from_str(PAPER).expect("parses");
        let mut pointers = Vec::new();
        key_pointers(&v, String::new(), &mut pointers);
        let p: String = pick.get(&pointers).clone();
        if let Some(slot) = v.pointer_mut(&p) {
            *slot = with;
        }
        exercise(Scenario::from_value(v))?;
    }

    #[test]
    fn random_values(v in arbitrary_json()) {
        exercise(Scenario::from_value(v))?;
    }

    #[test]
    fn random_overrides(
        overrides in prop::collection::vec(
            (
                prop_oneof![
                    Just("simulation.dt".to_owned()), Just("agents.count".to_owned()), Just("graph.pinning.1".to_owned()),
                    Just("graph.edges[0][1]".to_owned()), Just("formations.0.until".to_owned()), Just("leader.type".to_owned()),
                    Just("leader".to_owned()), Just("graph".to_owned()), Just("initial.a".to_owned()), Just("controller.alpha2".to_owned()),
                    Just("formations[2].offsets[1]".to_owned()), Just("sweep.runs".to_owned()),
                    "[a-z.\\[\\]0-9]{0,20}",
                ],
                prop_oneof![
                    Just("0".to_owned()), Just("-1".to_owned()), Just("1e308".to_owned()), Just("null".to_owned()),
                    Just("[1, 2]".to_owned()), Just("{\"type\": \"constant\", \"position\": [0, 0]}".to_owned()),
                    Just("constant".to_owned()), Just("[]".to_owned()), "[ -~]{0,12}",
                ],
            ),
            1..4,
        )
    ) {
        let texts: Vec<String> = overrides.into_iter().map(|(k, v)| format!("{k}={v}")).collect();
        exercise(Scenario::from_json_with_overrides(PAPER, &texts))?;
    }
}
