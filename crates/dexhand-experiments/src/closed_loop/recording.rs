//! The viewer's recording of a closed-loop run (`LoopOutput::recording`, format
//! [`dexhand::record`]): the model, and at each trace row the measured joint angles, the
//! targets, the touching fingertips with their contact forces and the object's pose.

use super::method_name;
use super::LoopScenario;
use dexhand::model::HandModel;
use dexhand::record::{ContactForce, ObjectShape, RecordedRun, Recording};
use dexhand::sim::object::ObjectSpec;
use dexhand::sim::{LoopSettings, LoopState};
use nalgebra::Vector3;

/// The frames a run collects for the viewer, one per trace row.
#[derive(Debug, Clone, Default)]
pub struct FrameLog {
    /// `(frames)` s.
    time: Vec<f64>,
    /// `(frames x n)` rad: measured joint angles.
    q: Vec<Vec<f64>>,
    /// `(frames x n_tips)` m: fingertip targets.
    targets: Vec<Vec<Option<[f64; 3]>>>,
    /// `(frames)`: the fingertips pressing on the object, with their contact forces.
    contacts: Vec<Vec<ContactForce>>,
    /// `(frames)` m: the sphere's centre.
    object_position: Vec<[f64; 3]>,
    /// `(frames)` rad: the knob's angle.
    object_angle: Vec<f64>,
}

impl FrameLog {
    /// An empty log with room for `frames` frames.
    pub fn with_capacity(frames: usize) -> Self {
        Self {
            time: Vec::with_capacity(frames),
            q: Vec::with_capacity(frames),
            targets: Vec::with_capacity(frames),
            contacts: Vec::with_capacity(frames),
            object_position: Vec::with_capacity(frames),
            object_angle: Vec::with_capacity(frames),
        }
    }

    /// Adds the frame of `state`.
    pub fn push(&mut self, state: &LoopState) {
        self.time.push(state.time);
        self.q.push(state.q.clone());
        self.targets.push(
            state
                .tip_targets
                .iter()
                .map(|p| Some([p.x, p.y, p.z]))
                .collect(),
        );
        self.contacts.push(
            state
                .contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| c.active && c.normal_force > 0.0)
                .map(|(tip, c)| ContactForce {
                    tip,
                    point: c.point.into(),
                    force: c.force().into(),
                })
                .collect(),
        );
        match state.object.spec {
            ObjectSpec::Sphere(_) => self.object_position.push(state.object.position.into()),
            ObjectSpec::Knob(_) => self.object_angle.push(state.object.angle),
            ObjectSpec::None => {}
        }
    }
}

/// The shape of `object` at rest.
fn object_shape(object: &ObjectSpec) -> Option<ObjectShape> {
    match *object {
        ObjectSpec::None => None,
        ObjectSpec::Sphere(s) => Some(ObjectShape::Sphere {
            center: s.center,
            radius: s.radius,
        }),
        ObjectSpec::Knob(k) => Some(ObjectShape::Knob {
            center: k.center,
            axis: Vector3::from(k.axis).normalize().into(),
            radius: k.radius,
            half_length: k.half_length,
        }),
    }
}

/// The recording of a run of `kind` on `model` with `settings` around `object`, from its
/// frames (decimated to [`dexhand::record::MAX_FRAMES`]). The trace files are not listed:
/// whoever writes them adds them.
pub fn loop_recording(
    kind: LoopScenario,
    model: &HandModel,
    settings: &LoopSettings,
    object: &ObjectSpec,
    frames: FrameLog,
) -> Recording {
    let mut recording = Recording::new(kind.name(), format!("dexhand run {}", kind.name()));
    let mut run = RecordedRun::new(
        method_name(&settings.ik_method),
        Some(recording.add_model(model)),
        "s",
    );
    run.tip_radius = Some(settings.contact.tip_radius);
    run.object = object_shape(object);
    run.time = frames.time;
    run.q = frames.q;
    run.targets = frames.targets;
    run.contacts = frames.contacts;
    run.object_position = frames.object_position;
    run.object_angle = frames.object_angle;
    recording.add_run(run);
    recording
}
