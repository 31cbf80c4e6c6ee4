//! The fluid leg stiffness `k(L)` of a double-acting hydraulic (or gas) cylinder, validated.

use crate::error::{Error, Result, finite};

/// A double-acting cylinder whose two fluid columns make the leg's axial stiffness depend on
/// its length `L`: chamber 1 (area `A₁`) lengthens the leg, chamber 2 (area `A₂`) shortens
/// it, so `V₁ = V₁⁰ + A₁(L − L_min)` and `V₂ = V₂⁰ + A₂(L_max − L)`. With the valves closed
/// each column is a spring: a small extension `dL` changes the pressures by
/// `dp₁ = −β A₁ dL / V₁` and `dp₂ = +β A₂ dL / V₂`, so the force `F = p₁A₁ − p₂A₂` changes by
/// `−k dL` with `k_fluid = β(A₁²/V₁ + A₂²/V₂)`; a structural stiffness `k_s` in series
/// (rod, mounts) gives `1/k = 1/k_fluid + 1/k_s`.
///
/// β is the oil's bulk modulus, or `n·p` for a gas spring (polytropic index times pressure,
/// linearised about that pressure). Same for every leg; the stroke `[L_min, L_max]` of the
/// legs is the actuator's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    bulk_modulus: f64,
    areas: [f64; 2],
    dead_volumes: [f64; 2],
    series_stiffness: Option<f64>,
}

impl Actuator {
    /// A validated actuator: β, areas and dead volumes finite and `> 0`, the series
    /// stiffness (if any) finite and `> 0`.
    pub fn new(
        bulk_modulus: f64,
        areas: [f64; 2],
        dead_volumes: [f64; 2],
        series_stiffness: Option<f64>,
    ) -> Result<Self> {
        let positive = |field: &str, v: f64, unit: &str| -> Result<()> {
            finite(field, v)?;
            if v <= 0.0 {
                return Err(Error::invalid(field, v, format!("must be > 0 {unit}")));
            }
            Ok(())
        };
        positive("legs.actuator.bulk_modulus", bulk_modulus, "Pa")?;
        for (i, a) in areas.iter().enumerate() {
            positive(&format!("legs.actuator.areas[{i}]"), *a, "m²")?;
        }
        for (i, v) in dead_volumes.iter().enumerate() {
            positive(
                &format!("legs.actuator.dead_volumes[{i}]"),
                *v,
                "m³ (a chamber's volume at the end of the stroke that makes it smallest)",
            )?;
        }
        if let Some(k) = series_stiffness {
            positive("legs.actuator.series_stiffness", k, "N/m")?;
        }
        Ok(Actuator { bulk_modulus, areas, dead_volumes, series_stiffness })
    }

    /// β, Pa.
    pub fn bulk_modulus(&self) -> f64 {
        self.bulk_modulus
    }

    /// `[A₁, A₂]`, m².
    pub fn areas(&self) -> [f64; 2] {
        self.areas
    }

    /// `[V₁⁰, V₂⁰]`, m³: chamber 1 at `L_min`, chamber 2 at `L_max`.
    pub fn dead_volumes(&self) -> [f64; 2] {
        self.dead_volumes
    }

    /// `k_s`, N/m, if any.
    pub fn series_stiffness(&self) -> Option<f64> {
        self.series_stiffness
    }

    /// The chamber volumes `[V₁, V₂]` at leg length `length` in the stroke
    /// `[length_min, length_max]`, m³.
    pub fn volumes(&self, length: f64, length_min: f64, length_max: f64) -> [f64; 2] {
        [
            self.dead_volumes[0] + self.areas[0] * (length - length_min),
            self.dead_volumes[1] + self.areas[1] * (length_max - length),
        ]
    }

    /// The axial stiffness at leg length `length`, N/m (`length` inside the stroke, where
    /// both volumes are positive).
    pub fn stiffness(&self, length: f64, length_min: f64, length_max: f64) -> f64 {
        let [v1, v2] = self.volumes(length, length_min, length_max);
        let [a1, a2] = self.areas;
        let fluid = self.bulk_modulus * (a1 * a1 / v1 + a2 * a2 / v2);
        match self.series_stiffness {
            Some(ks) => fluid * ks / (fluid + ks),
            None => fluid,
        }
    }
}
