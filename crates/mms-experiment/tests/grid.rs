//! Grid studies: every cell is the plain sweep with the same overrides, byte for byte but
//! the timing; bad cells are errors naming the cell and the field.

use mms_experiment::{
    Axis, Experiment, Grid, GridError, GridView, MAX_GRID_CELLS, Statistic, SweepOptions,
};
use mms_scenario::{PAPER_JSON, Scenario, ScenarioError};
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

const BASE: [&str; 1] = ["simulation.duration=1.5"];

fn load(cell: &[String]) -> Result<Scenario, ScenarioError> {
    let overrides: Vec<String> = BASE
        .iter()
        .map(|s| (*s).to_owned())
        .chain(cell.iter().cloned())
        .collect();
    Scenario::from_json_with_overrides(PAPER_JSON, &overrides)
}

fn options() -> SweepOptions {
    SweepOptions {
        runs: Some(5),
        seed: Some(11),
        threads: NonZeroUsize::new(2),
        lanes: None,
    }
}

fn without_timing(mut v: serde_json::Value) -> String {
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string(&v).unwrap()
}

#[test]
fn every_cell_is_the_plain_sweep_with_its_overrides() {
    let grid = Grid::parse(&["controller.beta=2,8", "simulation.dt=0.01,0.005"]).unwrap();
    let plan = grid.plan(load).unwrap();
    let never = AtomicBool::new(false);
    let summary = plan.sweep(options(), &|| {}, &never).unwrap();
    assert_eq!(summary.cells.len(), 4);
    let set = |k: &str, v: &str| format!("--set {k}={v}");
    let json = summary.to_json(&set);
    for (k, cell) in summary.cells.iter().enumerate() {
        let overrides = [
            vec!["simulation.duration=1.5".to_owned()],
            cell.cell.overrides.clone(),
        ]
        .concat();
        let plain =
            Experiment::new(Scenario::from_json_with_overrides(PAPER_JSON, &overrides).unwrap())
                .unwrap()
                .sweep(options(), &|| {}, &never)
                .unwrap();
        assert_eq!(
            without_timing(json["cells"][k]["summary"].clone()),
            without_timing(plain.to_json(&set)),
            "cell {}",
            cell.cell.label
        );
    }
    assert_eq!(json["cells"][1]["values"]["controller.beta"], 2);
    assert_eq!(json["cells"][1]["values"]["simulation.dt"], 0.005);
    assert_eq!(json["shape"], serde_json::json!([2, 2]));

    // The streamed file is the value's pretty text, byte for byte, and the view of the typed
    // summary is the view read back from the JSON.
    let mut streamed = Vec::new();
    summary.write_json(&set, &mut streamed).unwrap();
    assert_eq!(
        String::from_utf8(streamed).unwrap(),
        serde_json::to_string_pretty(&json).unwrap()
    );
    assert_eq!(summary.view(), GridView::from_json(&json).unwrap());
    assert_eq!(json["timing"]["threads"], summary.threads());

    // The view: one value per cell, rows per cell × interval × metric.
    let view = summary.view();
    let settled = view
        .statistic(Statistic::parse("formation.settled").unwrap(), 0)
        .unwrap();
    assert_eq!(settled.len(), 4);
    assert!(
        settled
            .iter()
            .all(|s| s.is_some_and(|s| (0.0..=5.0).contains(&s)))
    );
    assert_eq!(view.rows().len(), 4 * 5);
    // The effort's statistics are the cells' summaries': a smaller β asks for less torque.
    for (name, pick) in [
        (
            "effort.peak_median",
            (|e| e.peak.median) as fn(&mms_experiment::EffortSummary) -> Option<f64>,
        ),
        ("effort.rms_max", |e| e.rms.max),
        ("effort.runs", |e| Some(e.runs as f64)),
    ] {
        let values = view.statistic(Statistic::parse(name).unwrap(), 0).unwrap();
        for (value, cell) in values.iter().zip(&summary.cells) {
            assert_eq!(*value, pick(&cell.summary.intervals[0].effort), "{name}");
        }
    }
    let rms = view
        .statistic(Statistic::parse("effort.rms_median").unwrap(), 0)
        .unwrap();
    assert!(rms.iter().all(|v| v.is_some_and(|v| v > 0.0)), "{rms:?}");
    assert!(
        view.statistic(Statistic::parse("formation.median").unwrap(), 3)
            .is_err()
    );
}

#[test]
fn bad_cells_name_the_cell_and_the_field() {
    let plan = |specs: &[&str]| {
        Grid::parse(specs)
            .and_then(|g| g.plan(load))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        plan(&["controller.beta=2,-1"]),
        "grid cell controller.beta=-1: controller.beta: must be > 0, got -1"
    );
    let e = plan(&["controller.betta=2"]);
    assert!(
        e.starts_with(
            "grid cell controller.betta=2: override controller.betta: unknown field \"betta\""
        ),
        "{e}"
    );
    let e = plan(&["controller.beta=abc", "simulation.dt=0.01"]);
    assert!(
        e.starts_with(
            "grid cell controller.beta=abc, simulation.dt=0.01: controller.beta: expected a number"
        ),
        "{e}"
    );
    assert!(plan(&["controller.beta="]).contains("empty value list"));
}

/// Issue 23, item 2: the product of the axes' value counts is checked before any cell is
/// made: 10000 × 10000 cells (what allocated 9.6 GB and aborted) is an error at once, and
/// so is a product that does not fit in 64 bits; the limit itself is allowed.
#[test]
fn the_cell_count_is_bounded_before_anything_is_allocated() {
    let e = Grid::parse(&[
        "controller.beta=1:2:10000",
        "controller.alpha1=0.1:0.9:10000",
    ])
    .unwrap_err();
    assert!(matches!(
        e,
        GridError::TooManyCells {
            cells: Some(100_000_000),
            ..
        }
    ));
    assert_eq!(
        e.to_string(),
        "grid: 100000000 cells (10000 × 10000), more than the 1000000 a grid may have; use fewer values per axis or fewer axes"
    );
    let axes = ["a.a", "a.b", "a.c", "a.d", "a.e"].map(|p| format!("{p}=0:1:10000"));
    let e = Grid::parse(&axes).unwrap_err();
    assert!(
        matches!(e, GridError::TooManyCells { cells: None, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("grid: more than 2^64 cells (10000 × 10000 × 10000 × 10000 × 10000)"),
        "{e}"
    );
    // Axes of given values (Python's) are counted the same way.
    let values = |n: usize| (0..n).map(serde_json::Value::from).collect::<Vec<_>>();
    let axis = |p: &str, n| Axis::new(p, values(n)).unwrap();
    let grid = Grid::new(vec![axis("a.b", 1000), axis("c.d", 1000)]).unwrap();
    assert_eq!(grid.shape(), [1000, 1000]);
    assert_eq!(MAX_GRID_CELLS, 1_000_000);
    assert!(matches!(
        Grid::new(vec![axis("a.b", 1000), axis("c.d", 1001)]),
        Err(GridError::TooManyCells {
            cells: Some(1_001_000),
            ..
        })
    ));
}
