//! The displacement sensor: bandwidth, noise and quantisation.

use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Displacement sensor parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct SensorParams {
    /// RMS of the additive Gaussian noise \[m\] (default 1.12 um, the paper's
    /// measured figure; 0 for a noise-free run).
    pub noise_rms: f64,
    /// Quantisation step \[m\]; 0 for none.
    pub quantisation: f64,
    /// First-order bandwidth \[Hz\]; `None` for an ideal sensor.
    pub bandwidth_hz: Option<f64>,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            noise_rms: 1.12e-6,
            quantisation: 0.0,
            bandwidth_hz: None,
            seed: 1,
        }
    }
}

impl SensorParams {
    /// Checks every value; the error names the parameter and the rule.
    pub fn validate(&self) -> amb_core::Result<()> {
        use amb_core::validate::{non_negative, positive};
        non_negative("sensor noise RMS [m]", self.noise_rms)?;
        non_negative("sensor quantisation [m]", self.quantisation)?;
        if let Some(bw) = self.bandwidth_hz {
            positive("sensor bandwidth [Hz]", bw)?;
        }
        Ok(())
    }
}

/// A displacement sensor with state (filter, generator).
#[derive(Debug, Clone)]
pub struct DisplacementSensor {
    params: SensorParams,
    filtered: f64,
    rng: StdRng,
    normal: Normal<f64>,
}

impl DisplacementSensor {
    /// A sensor with validated parameters.
    pub fn new(params: SensorParams) -> Self {
        let sigma = if params.noise_rms > 0.0 {
            params.noise_rms
        } else {
            0.0
        };
        Self {
            params,
            filtered: 0.0,
            rng: StdRng::seed_from_u64(params.seed),
            // sigma >= 0 and finite (validated by the plant)
            normal: Normal::new(0.0, sigma)
                .unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero sigma")),
        }
    }

    /// Tracks the true displacement `q` \[m\] over `h` \[s\] (the bandwidth filter).
    #[inline]
    pub fn track(&mut self, q: f64, h: f64) {
        match self.params.bandwidth_hz {
            Some(bw) => {
                let a = 1.0 - (-2.0 * core::f64::consts::PI * bw * h).exp();
                self.filtered += a * (q - self.filtered);
            }
            None => self.filtered = q,
        }
    }

    /// Sets the filter to `q` \[m\] (at start).
    pub fn reset(&mut self, q: f64) {
        self.filtered = q;
    }

    /// One sample \[m\]: filtered displacement plus noise, quantised.
    #[inline]
    pub fn sample(&mut self) -> f64 {
        let mut y = self.filtered;
        if self.params.noise_rms > 0.0 {
            y += self.normal.sample(&mut self.rng);
        }
        if self.params.quantisation > 0.0 {
            y = (y / self.params.quantisation).round() * self.params.quantisation;
        }
        y
    }
}
