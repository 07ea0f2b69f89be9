//! # mms-draw
//!
//! The drawings of mms runs that both front ends make, in one place: the embedded font and
//! the agent colours (also those of `mms-cli simulate --plot`), and the animation of a
//! recorded run ([`animate`]: `mms-cli simulate --animate FILE` and Python's
//! `Trajectory.animate`).
//!
//! An animation frame shows, on the left, every agent's arm drawn as its links at q_i(t)
//! (the positions of [`mms_core::ArmPoints`]: each arm at its own base, the agents side by
//! side in rows; planar arms in their vertical plane, spatial arms in an oblique projection)
//! with a thin grey ghost of the arm at its target x0 + η_i; on the right, the joint-space
//! view of the formation (each agent's q_i and its target x0 + η_i in the plane of two
//! joints, with the leader's path); above, the time stamp, the dwell interval and the graph
//! in force, and a red frame with a label when the formation or the graph switches.
//!
//! The animation and the figures of `mms-cli simulate --plot` draw their bitmaps' wide lines
//! through [`RoundJoins`] (round joins: plotters' own leave a spike where a line folds back
//! sharply), their series with [`series()`] (clipped to the plot area) and their tick labels
//! with [`tick_format`]; the figures place text beside points with [`place_labels`].
#![warn(missing_docs)]

mod animation;
mod encode;
mod labels;
mod series;
mod stroke;
mod style;
mod ticks;

pub use animation::{
    Animation, AnimationError, AnimationOptions, AnimationSummary, Format, animate, check_output,
};
pub use labels::{LabelBox, place_labels};
pub use series::series;
pub use stroke::RoundJoins;
pub use style::{COLORS, FAMILY, FontError, color, extremes, padded, register_font};
pub use ticks::tick_format;
