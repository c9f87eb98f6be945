//! The traces of a closed-loop run, one [`TraceSchema`] per file: [`MOTOR_TRACE`]
//! (`motors.csv`), [`TIP_TRACE`] (`fingertips.csv`) and [`STATE_TRACE`] (`state.csv`).
//!
//! Each column is defined once, as a [`Column`]: its name, its unit, what it is, and how its
//! value is read from the loop. The header ([`TraceSchema::header`]) and every row
//! ([`TraceSchema::push_row`]) walk the same definition in the same order, so names and values
//! cannot drift apart. A column repeated per motor, fingertip or joint ([`Per`]) is named
//! `ENTITY_name` (the entity's name alone for an empty `name`), entity by entity.

use dexhand::control::Trace;
use dexhand::sim::ClosedLoop;

/// What a row reads: the loop after a tick, and that tick's latency.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// The loop.
    pub cl: &'a ClosedLoop,
    /// The tick's latency (completion - release), s.
    pub latency: f64,
}

/// What a group of columns is repeated over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Per {
    /// Once per row.
    Run,
    /// Per motor, in [`dexhand::sim::MOTOR_NAMES`] order.
    Motor,
    /// Per fingertip, in model order.
    Tip,
    /// Per joint, in model order.
    Joint,
}

/// One column of a trace (one per entity of its group).
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The name, or the suffix after `ENTITY_` in a repeated group.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// What the value is.
    pub meaning: &'static str,
    /// The value for entity `k` (0 for a [`Per::Run`] column).
    pub read: fn(&Sample<'_>, usize) -> f64,
}

/// The [`Column`] `name` (unit, meaning) that `read`s its value: one row of a schema.
const fn column(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    read: fn(&Sample<'_>, usize) -> f64,
) -> Column {
    Column {
        name,
        unit,
        meaning,
        read,
    }
}

/// Columns repeated over the same entities.
#[derive(Debug, Clone, Copy)]
pub struct ColumnGroup {
    /// The entities.
    pub per: Per,
    /// The columns, in order, for each entity.
    pub columns: &'static [Column],
}

/// The columns of one trace file.
#[derive(Debug, Clone, Copy)]
pub struct TraceSchema {
    /// The groups, in column order.
    pub groups: &'static [ColumnGroup],
}

#[rustfmt::skip]
const TIME: ColumnGroup = ColumnGroup {
    per: Per::Run,
    columns: &[column("t", "s", "simulated time at the end of the tick", |s, _| s.cl.state.time)],
};

/// `motors.csv`: per motor, its reference, angles, current, command and load.
#[rustfmt::skip]
pub const MOTOR_TRACE: TraceSchema = TraceSchema {
    groups: &[
        TIME,
        ColumnGroup {
            per: Per::Motor,
            columns: &[
                column("ref", "rad", "motor reference (with the joint-error correction)", |s, m| s.cl.state.motor_ref[m]),
                column("theta", "rad", "gearbox angle", |s, m| s.cl.state.actuated.states[m].angle),
                column("joint", "rad", "joint-side angle of the backlash (J1 + J2 for a pair)", |s, m| s.cl.state.actuated.states[m].joint_angle),
                column("current", "A", "armature current", |s, m| s.cl.state.actuated.states[m].current),
                column("voltage", "V", "voltage command", |s, m| s.cl.state.voltage[m]),
                column("offset", "rad", "outer-loop offset added to the position reference", |s, m| s.cl.state.offset[m]),
                column("load", "N m", "load torque of the contacts", |s, m| s.cl.state.motor_load[m]),
            ],
        },
    ],
};

/// `fingertips.csv`: per fingertip, its target and measured centre, error, forces and gap.
#[rustfmt::skip]
pub const TIP_TRACE: TraceSchema = TraceSchema {
    groups: &[
        TIME,
        ColumnGroup {
            per: Per::Tip,
            columns: &[
                column("x_ref", "m", "target x (world frame)", |s, t| s.cl.state.tip_targets[t].x),
                column("y_ref", "m", "target y", |s, t| s.cl.state.tip_targets[t].y),
                column("z_ref", "m", "target z", |s, t| s.cl.state.tip_targets[t].z),
                column("x", "m", "measured fingertip-centre x", |s, t| s.cl.state.tip_position(t).x),
                column("y", "m", "measured y", |s, t| s.cl.state.tip_position(t).y),
                column("z", "m", "measured z", |s, t| s.cl.state.tip_position(t).z),
                column("error", "m", "distance from the target", |s, t| (s.cl.state.tip_position(t) - s.cl.state.tip_targets[t]).norm()),
                column("force_ref", "N", "normal-force reference", |s, t| s.cl.state.force_ref[t]),
                column("force", "N", "contact normal force", |s, t| s.cl.state.contacts[t].normal_force),
                column("gap", "m", "distance to the object's surface (NaN: no surface in reach)", |s, t| {
                    Some(s.cl.state.contacts[t].gap).filter(|g| g.is_finite()).unwrap_or(f64::NAN)
                }),
            ],
        },
    ],
};

/// `state.csv`: the joints (reference and measured), the object and the loop.
#[rustfmt::skip]
pub const STATE_TRACE: TraceSchema = TraceSchema {
    groups: &[
        TIME,
        ColumnGroup {
            per: Per::Joint,
            columns: &[
                column("ref", "rad", "joint reference (IK)", |s, j| s.cl.state.q_ref[j]),
                column("", "rad", "measured joint angle", |s, j| s.cl.state.q[j]),
            ],
        },
        ColumnGroup {
            per: Per::Run,
            columns: &[
                column("knob_angle", "rad", "knob angle about its axis", |s, _| s.cl.state.object.angle),
                column("knob_speed", "rad/s", "knob speed", |s, _| s.cl.state.object.speed),
                column("object_x", "m", "object centre x (world frame)", |s, _| s.cl.state.object.position.x),
                column("object_y", "m", "object centre y", |s, _| s.cl.state.object.position.y),
                column("object_z", "m", "object centre z", |s, _| s.cl.state.object.position.z),
                column("push_x", "N", "external push on the object along x", |s, _| s.cl.state.push.x),
                column("ik_error", "m", "largest tip error of the IK's iterate", |s, _| s.cl.state.ik_last.max_error),
                column("latency", "s", "tick latency (completion - release)", |s, _| s.latency),
            ],
        },
    ],
};

/// Number of entities of `per` in `cl`.
fn count(per: Per, cl: &ClosedLoop) -> usize {
    match per {
        Per::Run => 1,
        Per::Motor => cl.state.actuated.len(),
        Per::Tip => cl.model().hand.n_tips(),
        Per::Joint => cl.model().hand.dof(),
    }
}

/// The name of `column` for entity `k` of `per`.
fn column_name(per: Per, cl: &ClosedLoop, k: usize, column: &Column) -> String {
    let entity = match per {
        Per::Run => return column.name.to_string(),
        Per::Motor => &cl.state.actuated.motors[k].name,
        Per::Tip => &cl.model().hand.tip_names()[k],
        Per::Joint => &cl.model().hand.joint_names()[k],
    };
    if column.name.is_empty() {
        entity.clone()
    } else {
        format!("{entity}_{}", column.name)
    }
}

impl TraceSchema {
    /// Calls `f(per, k, column)` for every column of a row, in order.
    fn for_each(&self, cl: &ClosedLoop, mut f: impl FnMut(Per, usize, &Column)) {
        for group in self.groups {
            for k in 0..count(group.per, cl) {
                for column in group.columns {
                    f(group.per, k, column);
                }
            }
        }
    }

    /// The column names for the loop `cl`.
    pub fn header(&self, cl: &ClosedLoop) -> Vec<String> {
        let mut names = Vec::new();
        self.for_each(cl, |per, k, c| names.push(column_name(per, cl, k, c)));
        names
    }

    /// The column names with their units and meanings, `(name, unit, meaning)`.
    pub fn describe(&self, cl: &ClosedLoop) -> Vec<(String, &'static str, &'static str)> {
        let mut out = Vec::new();
        self.for_each(cl, |per, k, c| {
            out.push((column_name(per, cl, k, c), c.unit, c.meaning))
        });
        out
    }

    /// Appends one row read from `sample` to `columns` (one per header name); allocation-free
    /// within the columns' capacity.
    pub fn push_row(&self, sample: &Sample<'_>, columns: &mut [Vec<f64>]) {
        let mut c = 0;
        self.for_each(sample.cl, |_, k, column| {
            columns[c].push((column.read)(sample, k));
            c += 1;
        });
        debug_assert_eq!(c, columns.len(), "one value per column");
    }

    /// An empty trace for `cl` with room for `rows` rows.
    pub fn empty_trace(&self, cl: &ClosedLoop, rows: usize) -> Trace {
        let names = self.header(cl);
        let columns = names.iter().map(|_| Vec::with_capacity(rows)).collect();
        Trace { names, columns }
    }
}

/// The three traces of a run, filled row by row.
#[derive(Debug, Clone)]
pub struct LoopTraces {
    /// [`MOTOR_TRACE`].
    pub motors: Trace,
    /// [`TIP_TRACE`].
    pub tips: Trace,
    /// [`STATE_TRACE`].
    pub state: Trace,
}

impl LoopTraces {
    /// Empty traces for `cl` with room for `rows` rows.
    pub fn new(cl: &ClosedLoop, rows: usize) -> Self {
        Self {
            motors: MOTOR_TRACE.empty_trace(cl, rows),
            tips: TIP_TRACE.empty_trace(cl, rows),
            state: STATE_TRACE.empty_trace(cl, rows),
        }
    }

    /// Appends one row to each trace.
    pub fn push_row(&mut self, sample: &Sample<'_>) {
        MOTOR_TRACE.push_row(sample, &mut self.motors.columns);
        TIP_TRACE.push_row(sample, &mut self.tips.columns);
        STATE_TRACE.push_row(sample, &mut self.state.columns);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexhand::model::builtin::shadow_hand;
    use dexhand::sim::object::{ObjectSpec, Sphere};
    use dexhand::sim::LoopSettings;
    use std::collections::HashSet;

    fn a_loop() -> ClosedLoop {
        let model = shadow_hand();
        let q0 = model.mid_range();
        let object = ObjectSpec::Sphere(Sphere {
            center: [0.0, -0.2, 0.35],
            radius: 0.02,
            mount: None,
        });
        ClosedLoop::new(model, LoopSettings::default(), object, &q0).unwrap()
    }

    /// Header and row come from the same definition: equal widths, unique names, and each
    /// value where its name says (spot checks against the loop's state).
    #[test]
    fn header_and_rows_agree_and_names_are_unique() {
        let mut cl = a_loop();
        cl.tick().unwrap();
        let sample = Sample {
            cl: &cl,
            latency: 1.5e-4,
        };
        for schema in [MOTOR_TRACE, TIP_TRACE, STATE_TRACE] {
            let header = schema.header(&cl);
            let mut columns = vec![Vec::new(); header.len()];
            schema.push_row(&sample, &mut columns);
            assert!(columns.iter().all(|c| c.len() == 1));
            let unique: HashSet<&String> = header.iter().collect();
            assert_eq!(unique.len(), header.len(), "duplicate column names");
            assert_eq!(header[0], "t");
            assert_eq!(columns[0][0], cl.state.time);
            assert_eq!(schema.describe(&cl).len(), header.len());
        }
        let traces = {
            let mut t = LoopTraces::new(&cl, 4);
            t.push_row(&sample);
            t.push_row(&sample);
            t
        };
        let state = &traces.state;
        assert_eq!(state.names.len(), 1 + 2 * cl.model().hand.dof() + 8);
        let j = cl.model().hand.joint_index("FFJ3").unwrap();
        assert_eq!(state.column("FFJ3").unwrap()[1], cl.state.q[j]);
        assert_eq!(state.column("FFJ3_ref").unwrap()[1], cl.state.q_ref[j]);
        assert_eq!(state.column("latency").unwrap(), &[1.5e-4, 1.5e-4]);
        let m = dexhand::sim::MOTOR_NAMES
            .iter()
            .position(|n| *n == "THJ5")
            .unwrap();
        assert_eq!(
            traces.motors.column("THJ5_current").unwrap()[0],
            cl.state.actuated.states[m].current
        );
        assert_eq!(traces.motors.names.len(), 1 + 7 * 20);
        let p = cl.state.tip_position(2);
        let name = &cl.model().hand.tip_names()[2];
        assert_eq!(traces.tips.column(&format!("{name}_y")).unwrap()[0], p.y);
        assert_eq!(traces.tips.names.len(), 1 + 10 * cl.model().hand.n_tips());
    }
}
