//! The three terrain classes the TDSM paper recognises, in the paper's table order, and per-class values.

use serde::{Deserialize, Serialize};

/// A terrain class. The order (uphill, flat, downhill) is the paper's row and column order (Tables 3–6).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Terrain {
    /// Walking up a slope.
    Uphill,
    /// Level ground.
    Flat,
    /// Walking down a slope.
    Downhill,
}

impl Terrain {
    /// Every class, in table order.
    pub const ALL: [Terrain; 3] = [Terrain::Uphill, Terrain::Flat, Terrain::Downhill];

    /// How many classes there are: the width of the networks' output layer.
    pub const COUNT: usize = 3;

    /// Position in table order, which is also the network output index.
    pub fn index(self) -> usize {
        match self {
            Terrain::Uphill => 0,
            Terrain::Flat => 1,
            Terrain::Downhill => 2,
        }
    }

    /// Inverse of [`Terrain::index`]; `None` past the last class.
    pub fn from_index(index: usize) -> Option<Terrain> {
        Terrain::ALL.get(index).copied()
    }

    /// Lower-case name, as used in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Terrain::Uphill => "uphill",
            Terrain::Flat => "flat",
            Terrain::Downhill => "downhill",
        }
    }

    /// The class of a ground slope in radians (positive climbs), with `flat_band` either side of level
    /// counted as flat.
    pub fn from_slope(slope: f64, flat_band: f64) -> Terrain {
        if slope > flat_band {
            Terrain::Uphill
        } else if slope < -flat_band {
            Terrain::Downhill
        } else {
            Terrain::Flat
        }
    }
}

impl std::fmt::Display for Terrain {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(self.name())
    }
}

/// One value per terrain class, named so that JSON reads `{"uphill": …, "flat": …, "downhill": …}`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerTerrain<T> {
    /// Value for uphill.
    pub uphill: T,
    /// Value for flat ground.
    pub flat: T,
    /// Value for downhill.
    pub downhill: T,
}

impl<T: Copy> PerTerrain<T> {
    /// The value for one class.
    pub fn get(&self, terrain: Terrain) -> T {
        match terrain {
            Terrain::Uphill => self.uphill,
            Terrain::Flat => self.flat,
            Terrain::Downhill => self.downhill,
        }
    }

    /// Set the value for one class.
    pub fn set(&mut self, terrain: Terrain, value: T) {
        match terrain {
            Terrain::Uphill => self.uphill = value,
            Terrain::Flat => self.flat = value,
            Terrain::Downhill => self.downhill = value,
        }
    }

    /// Build from a function of the class.
    pub fn from_fn(mut value: impl FnMut(Terrain) -> T) -> Self {
        PerTerrain {
            uphill: value(Terrain::Uphill),
            flat: value(Terrain::Flat),
            downhill: value(Terrain::Downhill),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_round_trips_and_stops_at_three() {
        for terrain in Terrain::ALL {
            assert_eq!(Terrain::from_index(terrain.index()), Some(terrain));
        }
        assert_eq!(Terrain::from_index(3), None);
    }

    #[test]
    fn slope_classes_respect_the_flat_band() {
        let band = 1.0_f64.to_radians();
        assert_eq!(Terrain::from_slope(4.0_f64.to_radians(), band), Terrain::Uphill);
        assert_eq!(
            Terrain::from_slope(-4.0_f64.to_radians(), band),
            Terrain::Downhill
        );
        assert_eq!(Terrain::from_slope(0.5_f64.to_radians(), band), Terrain::Flat);
    }
}
