//! What a case records at every output step: the nine channels of `proto::trace`
//! (surge, sway, heave [m]; roll, pitch, yaw [deg]; the three fairlead tensions [N]).

use crate::math::Vec6;
use crate::mooring::DynamicMooring;
use crate::platform::trace::Trace;

/// Lines recorded: a model with fewer records zero tension for the missing ones.
const RECORDED_LINES: usize = 3;

/// Appends the state `x` and the lines' fairlead tensions to `trace`.
pub(super) fn record(trace: &mut Trace, x: &Vec6, lines: &DynamicMooring) {
    let mut t = lines.fairlead_tensions_n();
    t.resize(RECORDED_LINES, 0.0);
    trace.push([
        x[0],
        x[1],
        x[2],
        x[3].to_degrees(),
        x[4].to_degrees(),
        x[5].to_degrees(),
        t[0],
        t[1],
        t[2],
    ]);
}
