//! Objects the fingertips touch: a sphere (fixed, or on a spring-damper mount so it can be
//! pushed) and a cylindrical knob that turns about its axis with inertia and damping.
//!
//! Each object answers one geometric query, [`Object::surface`]: for a point `p` (a
//! fingertip-sphere centre) the signed distance to the surface, the outward unit normal and
//! the surface velocity at the closest point; and is advanced by [`Object::step`] under the
//! contact forces it receives. Frames: the model's world frame, SI units.

use super::SimError;
use crate::error::{check_range, Range};
use nalgebra::Vector3;
use serde::Serialize;

/// A spring-damper mount of a sphere to its rest position (`m x'' = F - k (x - x0) - d x'`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mount {
    /// Mass, kg. Range (0, 100].
    pub mass: f64,
    /// Stiffness, N/m. Range [0, 1e6].
    pub stiffness: f64,
    /// Damping, N s/m. Range [0, 1e4].
    pub damping: f64,
}

impl Default for Mount {
    fn default() -> Self {
        Self {
            mass: 0.1,
            stiffness: 300.0,
            damping: 4.0,
        }
    }
}

/// A sphere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sphere {
    /// Rest position of the centre, m, world frame.
    pub center: [f64; 3],
    /// Radius, m. Range (0, 1].
    pub radius: f64,
    /// `None`: fixed in space; `Some`: translates on a spring-damper mount.
    pub mount: Option<Mount>,
}

/// A cylindrical knob on a fixed axle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Knob {
    /// A point on the axis (the middle of the cylinder), m, world frame.
    pub center: [f64; 3],
    /// Axis direction (normalised on use); the knob angle is positive about it.
    pub axis: [f64; 3],
    /// Radius, m. Range (0, 1].
    pub radius: f64,
    /// Half-length along the axis, m. Range (0, 1].
    pub half_length: f64,
    /// Moment of inertia about the axis, kg m^2. Range (0, 10].
    pub inertia: f64,
    /// Viscous damping of the axle, N m s/rad. Range [0, 100].
    pub damping: f64,
}

/// The object of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum ObjectSpec {
    /// No object (free motion).
    None,
    /// A sphere.
    Sphere(Sphere),
    /// A knob.
    Knob(Knob),
}

impl ObjectSpec {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            ObjectSpec::None => Ok(()),
            ObjectSpec::Sphere(s) => {
                for c in s.center {
                    check_range("sphere center", c, Range::closed(-10.0, 10.0).unit("m"))?;
                }
                check_range(
                    "sphere radius",
                    s.radius,
                    Range::open_low(0.0, 1.0).unit("m"),
                )?;
                if let Some(m) = s.mount {
                    check_range("mount mass", m.mass, Range::open_low(0.0, 100.0).unit("kg"))?;
                    check_range(
                        "mount stiffness",
                        m.stiffness,
                        Range::closed(0.0, 1e6).unit("N/m"),
                    )?;
                    check_range(
                        "mount damping",
                        m.damping,
                        Range::closed(0.0, 1e4).unit("N s/m"),
                    )?;
                }
                Ok(())
            }
            ObjectSpec::Knob(k) => {
                for c in k.center {
                    check_range("knob center", c, Range::closed(-10.0, 10.0).unit("m"))?;
                }
                let a = Vector3::from(k.axis).norm();
                check_range(
                    "knob axis norm",
                    a,
                    Range::open_low(1e-9, 1e9).unit("(a non-zero axis)"),
                )?;
                check_range("knob radius", k.radius, Range::open_low(0.0, 1.0).unit("m"))?;
                check_range(
                    "knob half_length",
                    k.half_length,
                    Range::open_low(0.0, 1.0).unit("m"),
                )?;
                check_range(
                    "knob inertia",
                    k.inertia,
                    Range::open_low(0.0, 10.0).unit("kg m^2"),
                )?;
                Ok(check_range(
                    "knob damping",
                    k.damping,
                    Range::closed(0.0, 100.0).unit("N m s/rad"),
                )?)
            }
        }
    }
}

/// The closest surface point to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Signed distance from the surface, m (negative inside).
    pub distance: f64,
    /// Outward unit normal at the closest point.
    pub normal: Vector3<f64>,
    /// Velocity of the object's material at the closest surface point, m/s.
    pub velocity: Vector3<f64>,
    /// The closest surface point, m.
    pub point: Vector3<f64>,
}

/// An object and its state.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The description.
    pub spec: ObjectSpec,
    /// Sphere centre, m (the knob's centre for a knob).
    pub position: Vector3<f64>,
    /// Sphere velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Knob angle about its axis, rad (0 at the start).
    pub angle: f64,
    /// Knob speed, rad/s.
    pub speed: f64,
    axis: Vector3<f64>,
}

impl Object {
    /// The object at rest.
    pub fn new(spec: ObjectSpec) -> Result<Self, SimError> {
        spec.validate()?;
        let (position, axis) = match spec {
            ObjectSpec::None => (Vector3::zeros(), Vector3::z()),
            ObjectSpec::Sphere(s) => (Vector3::from(s.center), Vector3::z()),
            ObjectSpec::Knob(k) => (Vector3::from(k.center), Vector3::from(k.axis).normalize()),
        };
        Ok(Self {
            spec,
            position,
            velocity: Vector3::zeros(),
            angle: 0.0,
            speed: 0.0,
            axis,
        })
    }

    /// The knob's unit axis (`z` for other objects).
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// The closest surface point to `p`; `None` without an object, or beyond the knob's ends
    /// (the knob's flat faces are not contact surfaces).
    pub fn surface(&self, p: &Vector3<f64>) -> Option<SurfacePoint> {
        match self.spec {
            ObjectSpec::None => None,
            ObjectSpec::Sphere(s) => {
                let r = p - self.position;
                let len = r.norm();
                let normal = if len > 1e-12 { r / len } else { Vector3::z() };
                Some(SurfacePoint {
                    distance: len - s.radius,
                    normal,
                    velocity: self.velocity,
                    point: self.position + s.radius * normal,
                })
            }
            ObjectSpec::Knob(k) => {
                let r = p - self.position;
                let axial = r.dot(&self.axis);
                if axial.abs() > k.half_length {
                    return None;
                }
                let radial = r - axial * self.axis;
                let len = radial.norm();
                let normal = if len > 1e-12 {
                    radial / len
                } else {
                    self.axis.cross(&Vector3::x()).normalize()
                };
                let arm = k.radius * normal;
                Some(SurfacePoint {
                    distance: len - k.radius,
                    normal,
                    velocity: self.speed * self.axis.cross(&arm),
                    point: self.position + axial * self.axis + arm,
                })
            }
        }
    }

    /// Advances the object by `dt` (s) under the total contact force it receives
    /// (`force`, N, world frame), the contact torque about the knob's axis (`torque`, N m),
    /// and an external push on the sphere (`push`, N).
    ///
    /// The knob's `I w' = tau - c w` is integrated exactly with `tau` held over the step; the
    /// mounted sphere by semi-implicit Euler (stable for `dt sqrt(k/m) < 2`).
    pub fn step(&mut self, dt: f64, force: &Vector3<f64>, torque: f64, push: &Vector3<f64>) {
        match self.spec {
            ObjectSpec::None => {}
            ObjectSpec::Sphere(s) => {
                if let Some(m) = s.mount {
                    let x0 = Vector3::from(s.center);
                    let acc = (force + push
                        - m.stiffness * (self.position - x0)
                        - m.damping * self.velocity)
                        / m.mass;
                    self.velocity += dt * acc;
                    self.position += dt * self.velocity;
                }
            }
            ObjectSpec::Knob(k) => {
                let w0 = self.speed;
                if k.damping > 0.0 {
                    let a = k.damping / k.inertia;
                    let e = (-a * dt).exp();
                    let w_inf = torque / k.damping;
                    self.speed = w_inf + (w0 - w_inf) * e;
                    // exact angle increment of the same solution
                    self.angle += w_inf * dt + (w0 - w_inf) * (1.0 - e) / a;
                } else {
                    self.speed = w0 + dt * torque / k.inertia;
                    self.angle += 0.5 * (w0 + self.speed) * dt;
                }
            }
        }
    }

    /// Kinetic plus mount-spring energy of the object, J.
    pub fn energy(&self) -> f64 {
        match self.spec {
            ObjectSpec::None => 0.0,
            ObjectSpec::Sphere(s) => s.mount.map_or(0.0, |m| {
                0.5 * m.mass * self.velocity.norm_squared()
                    + 0.5 * m.stiffness * (self.position - Vector3::from(s.center)).norm_squared()
            }),
            ObjectSpec::Knob(k) => 0.5 * k.inertia * self.speed * self.speed,
        }
    }
}
