//! `mms-cli validate`: the scenario's derived facts and warnings.

use crate::cli::ValidateArgs;
use crate::exit_codes::ExitCode;
use crate::load;
use crate::table::instant;
use anyhow::Result;
use mms_scenario::{Facts, JointFacts, agent_list, num};
use std::fmt::Write as _;
use std::io::Write;

/// Runs the subcommand: exit 0 if the scenario is valid, warnings or not.
pub fn run(args: &ValidateArgs) -> Result<ExitCode> {
    let scenario = load::scenario(&args.scenario)?;
    let facts = scenario.facts();
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&facts)?;
        s.push('\n');
        s
    } else {
        describe(&facts, &scenario.description)
    };
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(ExitCode::Success)
}

fn list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| fixed(x, 4)).collect();
    format!("{{{}}}", parts.join(", "))
}

/// `x` with `decimals` decimals, without the sign of a value that rounds to zero (an
/// eigenvalue 0 computed as -1e-17 is `0.0000`, not `-0.0000`).
fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// A joint's limits as text: `[-2.9, 2.9] rad, |q̇| ≤ 2.175 rad/s, |τ| ≤ 87 N·m` (a
/// prismatic joint's in m, m/s and N), each part `no …` where the file gives none.
fn limits(j: &JointFacts) -> String {
    let kind = if j.kind == mms_core::JointKind::Prismatic.name() {
        mms_core::JointKind::Prismatic
    } else {
        mms_core::JointKind::Revolute
    };
    let (position, rate, effort) = kind.units();
    let range = if j.lower.is_finite() && j.upper.is_finite() {
        format!("[{}, {}] {position}", num(j.lower), num(j.upper))
    } else {
        "no position limits".to_owned()
    };
    let bound = |x: f64, what: &str, unit: &str| {
        if x.is_finite() {
            format!("{what} ≤ {} {unit}", num(x))
        } else {
            format!("no {what} limit")
        }
    };
    format!(
        "{range}, {}, {}",
        bound(j.velocity, "|q̇|", rate),
        bound(j.effort, "|τ|", effort)
    )
}

/// The facts as text.
fn describe(f: &Facts, description: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scenario {}: valid", f.name);
    if !description.is_empty() {
        let _ = writeln!(out, "  {description}");
    }
    let _ = writeln!(out, "agents n = {}, joints m = {}", f.n, f.m);
    for arm in &f.urdf_arms {
        let _ = writeln!(
            out,
            "arm of agents {}: {} (robot \"{}\"), joints from the base (limits from the file):",
            agent_list(&arm.agents),
            arm.path,
            arm.robot
        );
        for (k, j) in arm.joints.iter().enumerate() {
            let _ = writeln!(out, "  q{} {}: {}", k + 1, j.name, limits(j));
        }
        if !arm.locked.is_empty() {
            let held: Vec<String> = arm
                .locked
                .iter()
                .map(|j| format!("{} = {}", j.name, j.value))
                .collect();
            let _ = writeln!(out, "  locked: {}", held.join(", "));
        }
    }
    let _ = writeln!(
        out,
        "controller: α1 = {}, α2 = {} (Theorem 1 wants 2α1/(α1+1) = {:.6}), β = {}",
        f.alpha1,
        f.alpha2,
        2.0 * f.alpha1 / (f.alpha1 + 1.0),
        f.beta
    );
    let a2 = if f.jerk_sup < f.beta {
        "holds"
    } else {
        "FAILS"
    };
    match &f.master {
        None => {
            let _ = writeln!(
                out,
                "leader: sup‖ȧ0‖ = {:.6} vs β = {} (A2 {a2})",
                f.jerk_sup, f.beta
            );
        }
        Some(m) => {
            let _ = writeln!(
                out,
                "leader: a {} master arm, drive {} ({} servo)",
                m.arm, m.drive, m.servo
            );
            let jerk = if f.jerk_sup.is_finite() {
                format!(
                    "≈ {:.6} vs β = {} (A2 {a2} on the estimate: the reference's jerk bound)",
                    f.jerk_sup, f.beta
                )
            } else {
                "not known before the run (an open-loop torque)".to_owned()
            };
            let _ = writeln!(
                out,
                "  sup‖ȧ0‖ {jerk}; a sweep measures the master's max ‖Δa0‖/h and takes T_f from that"
            );
        }
    }
    let _ = writeln!(
        out,
        "time: dt = {} s, duration = {} s, {} periods",
        f.dt, f.duration, f.periods
    );
    let _ = writeln!(out, "graph intervals:");
    for (s, g) in f.graph_intervals.iter().enumerate() {
        let end = g.end.map_or_else(|| "end".to_owned(), instant);
        let reach = if g.unreachable.is_empty() {
            "every agent reaches the leader (A1 holds)".to_owned()
        } else {
            format!(
                "unreachable from the leader: {} (A1 FAILS)",
                mms_scenario::agent_list(&g.unreachable)
            )
        };
        let _ = writeln!(out, "  {s}: [{}, {end}): {reach}", instant(g.start));
        let _ = writeln!(
            out,
            "     {} edges, degree {}..{}, {} pinned",
            g.edges, g.degree_min, g.degree_max, g.pinned
        );
        if g.eigenvalues.is_empty() {
            let how_min = if !g.unreachable.is_empty() {
                "A1 fails: exactly 0".to_owned()
            } else if g.lambda_min_is_exact {
                format!(
                    "{} with certified shifts, {} solves, {} Cholesky factors; \
                     λmin ∈ ({:.9e}, {:.9e}], relative width {:.1e}",
                    g.lambda_min_method,
                    g.lambda_min_solves,
                    g.lambda_min_factorizations,
                    g.lambda_min_lower,
                    g.lambda_min,
                    (g.lambda_min - g.lambda_min_lower) / g.lambda_min
                )
            } else {
                format!(
                    "approximate from above: {}, {} products, the factor did not fit",
                    g.lambda_min_method, g.lambda_min_solves
                )
            };
            let how_max = if g.lambda_max_is_bound {
                "Gershgorin bound"
            } else {
                "Lanczos"
            };
            let _ = writeln!(
                out,
                "     L + diag P: λmin {} ({how_min}), λmax {} {} ({how_max})",
                fixed(g.lambda_min, 6),
                if g.lambda_max_is_bound { "≤" } else { "=" },
                fixed(g.lambda_max, 4)
            );
        } else {
            let _ = writeln!(
                out,
                "     eig(L + diag P) = {} (λmin {}, λmax {})",
                list(&g.eigenvalues),
                fixed(g.lambda_min, 4),
                fixed(g.lambda_max, 4)
            );
        }
    }
    let _ = writeln!(out, "dwell intervals (formations):");
    for (s, iv) in f.dwell_intervals.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {s}: [{}, {}) s, {} s",
            instant(iv.start),
            instant(iv.end),
            iv.end - iv.start
        );
    }
    match f.worst_estimator_bound {
        Some(tf) => {
            let how = if f.worst_estimator_bound_exact {
                "worst initial estimates of the box"
            } else {
                "an upper bound over the box"
            };
            if f.master.is_some() {
                let _ = writeln!(
                    out,
                    "estimator bound T_f ≈ {tf:.4} s ({how}, from the estimate of sup‖ȧ0‖; \
                     a sweep takes it from the master's measured jerk, or reports none)"
                );
            } else {
                let _ = writeln!(out, "estimator bound T_f = {tf:.4} s ({how})");
            }
        }
        None => {
            let why = if f.master.is_some() && !f.jerk_sup.is_finite() {
                "the master's jerk is known only after the run"
            } else {
                "A1 or A2 fails in the first graph"
            };
            let _ = writeln!(out, "estimator bound T_f: none ({why})");
        }
    }
    if f.warnings.is_empty() {
        let _ = writeln!(out, "warnings: none");
    } else {
        let _ = writeln!(out, "warnings:");
        for w in &f.warnings {
            let _ = writeln!(out, "  - {w}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::fixed;

    #[test]
    fn values_that_round_to_zero_have_no_sign() {
        assert_eq!(fixed(-1e-17, 4), "0.0000");
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-0.00005, 4), "-0.0001");
        assert_eq!(fixed(-0.5, 2), "-0.50");
        assert_eq!(fixed(2.26, 1), "2.3");
    }
}
