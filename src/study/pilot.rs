//! Pilots: a few designs evenly spread over a study (`whipple run --limit N`), to time it and look
//! at it before the whole run.

use super::Study;

impl Study {
    /// The pilot of this study: `n` designs (at most all) evenly spread over it, design `j` of the
    /// pilot being design `⌊j·D/n⌋` of the study (`D` its design count), so every axis is visited.
    /// Its `design` column holds the study's indices.
    pub fn pilot(&self, n: u64) -> Study {
        let mut p = self.clone();
        let of = self.pilot_of.unwrap_or(self.designs);
        p.designs = n.min(self.designs);
        p.pilot_of = Some(of);
        p
    }

    /// The design count of the whole study, when this is a pilot of it ([`Study::pilot`]).
    pub fn pilot_of(&self) -> Option<u64> {
        self.pilot_of
    }

    /// The index in the whole study of design `j` of this one (`j` itself unless a pilot).
    pub fn index_of(&self, j: u64) -> u64 {
        match self.pilot_of {
            Some(of) => spread(j, self.designs, of),
            None => j,
        }
    }
}

/// Design `j` of `n` spread evenly over `total`: ⌊j·total/n⌋, exact for any counts.
pub fn spread(j: u64, n: u64, total: u64) -> u64 {
    (u128::from(j) * u128::from(total) / u128::from(n.max(1))) as u64
}
