//! Snapshots as bytes (feature `planning`): what travels between the browser's workers when
//! they plan together (method §6.3). postcard over rapier's serde for the physics, and wire types
//! of our own for the rest.

use super::*;

impl Snapshot {
    /// The snapshot as bytes, to send to another process or Web Worker: restoring
    /// [`Snapshot::from_bytes`] of them continues bit for bit as this snapshot does (floats
    /// travel as their bytes). Only a simulation of the same robot, failures and parameters may
    /// restore it, as with the snapshot itself.
    pub fn to_bytes(&self) -> Vec<u8> {
        let wire = Wire {
            version: WIRE_VERSION,
            physics: &self.physics,
            hinges: self.hinges.iter().map(WireHinge::of).collect(),
            setpoints: &self.setpoints,
            step: self.step,
            clock_epoch: self.clock_epoch,
            pending: &self.pending,
            accuracy: WireAccuracy::of(&self.accuracy),
            diverged: self.diverged.as_ref().map(WireDivergence::of),
        };
        // Serialising plain data into a growing buffer cannot fail.
        postcard::to_allocvec(&wire).unwrap_or_default()
    }

    /// Read a snapshot written by [`Snapshot::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, SnapshotError> {
        let wire: Wire<Physics, Vec<f64>, Vec<(u64, Failure)>> =
            postcard::from_bytes(bytes).map_err(|e| SnapshotError::Malformed(e.to_string()))?;
        if wire.version != WIRE_VERSION {
            return Err(SnapshotError::Version(wire.version));
        }
        Ok(Snapshot {
            physics: wire.physics,
            hinges: wire.hinges.into_iter().map(WireHinge::into_hinge).collect(),
            setpoints: wire.setpoints,
            step: wire.step,
            clock_epoch: wire.clock_epoch,
            pending: wire.pending,
            accuracy: wire.accuracy.into_accuracy(),
            diverged: wire.diverged.map(WireDivergence::into_divergence),
        })
    }
}

/// A snapshot on the wire. Its own types, plainly tagged, because the public ones carry JSON
/// attributes (internal tags, flattening, skipped fields) that a compact binary format cannot
/// read back. Generic so that writing borrows and reading owns.
#[derive(Serialize, serde::Deserialize)]
struct Wire<P, S, F> {
    version: u32,
    physics: P,
    hinges: Vec<WireHinge>,
    setpoints: S,
    step: u64,
    clock_epoch: u64,
    pending: F,
    accuracy: WireAccuracy,
    diverged: Option<WireDivergence>,
}

#[derive(Serialize, serde::Deserialize)]
struct WireHinge {
    joint: Option<ImpulseJointHandle>,
    body1: usize,
    body2: usize,
    state: WireHingeState,
    angle: f64,
    limited: bool,
}

#[derive(Serialize, serde::Deserialize)]
enum WireHingeState {
    Healthy,
    Fixed(f64),
    Free,
    Locked,
}

impl WireHinge {
    fn of(h: &Hinge) -> WireHinge {
        WireHinge {
            joint: h.joint,
            body1: h.body1,
            body2: h.body2,
            state: match h.state {
                HingeState::Healthy => WireHingeState::Healthy,
                HingeState::Fixed { angle_rad } => WireHingeState::Fixed(angle_rad),
                HingeState::Free => WireHingeState::Free,
                HingeState::Locked => WireHingeState::Locked,
            },
            angle: h.angle,
            limited: h.limited,
        }
    }

    fn into_hinge(self) -> Hinge {
        Hinge {
            joint: self.joint,
            body1: self.body1,
            body2: self.body2,
            state: match self.state {
                WireHingeState::Healthy => HingeState::Healthy,
                WireHingeState::Fixed(angle_rad) => HingeState::Fixed { angle_rad },
                WireHingeState::Free => HingeState::Free,
                WireHingeState::Locked => HingeState::Locked,
            },
            angle: self.angle,
            limited: self.limited,
        }
    }
}

#[derive(Serialize, serde::Deserialize)]
struct WireAccuracy([f64; 5], u64);

impl WireAccuracy {
    fn of(a: &Accuracy) -> WireAccuracy {
        WireAccuracy(
            [
                a.max_hinge_separation_m,
                a.max_tracking_error_rad,
                a.rms_tracking_error_rad,
                a.max_penetration_m,
                a.sum_sq_tracking,
            ],
            a.tracking_samples,
        )
    }

    fn into_accuracy(self) -> Accuracy {
        let [max_hinge_separation_m, max_tracking_error_rad, rms_tracking_error_rad, max_penetration_m, sum_sq_tracking] =
            self.0;
        Accuracy {
            max_hinge_separation_m,
            max_tracking_error_rad,
            rms_tracking_error_rad,
            max_penetration_m,
            sum_sq_tracking,
            tracking_samples: self.1,
        }
    }
}

#[derive(Serialize, serde::Deserialize)]
struct WireDivergence {
    step: u64,
    time_s: f64,
    kind: WireDivergenceKind,
}

#[derive(Serialize, serde::Deserialize)]
enum WireDivergenceKind {
    NotFinite(usize),
    OutOfBounds(usize, [f64; 3]),
    TooFast(usize, f64),
    TornHinge(usize, f64),
}

impl WireDivergence {
    fn of(d: &Divergence) -> WireDivergence {
        use DivergenceKind as K;
        use WireDivergenceKind as W;
        WireDivergence {
            step: d.step,
            time_s: d.time_s,
            kind: match d.kind {
                K::NotFinite { body } => W::NotFinite(body),
                K::OutOfBounds { body, position } => W::OutOfBounds(body, position),
                K::TooFast { body, speed_m_s } => W::TooFast(body, speed_m_s),
                K::TornHinge {
                    module,
                    separation_m,
                } => W::TornHinge(module, separation_m),
            },
        }
    }

    fn into_divergence(self) -> Divergence {
        use DivergenceKind as K;
        use WireDivergenceKind as W;
        Divergence {
            step: self.step,
            time_s: self.time_s,
            kind: match self.kind {
                W::NotFinite(body) => K::NotFinite { body },
                W::OutOfBounds(body, position) => K::OutOfBounds { body, position },
                W::TooFast(body, speed_m_s) => K::TooFast { body, speed_m_s },
                W::TornHinge(module, separation_m) => K::TornHinge {
                    module,
                    separation_m,
                },
            },
        }
    }
}
