//! Photon lines of the isotopes of nuclear medicine, per decay.
//!
//! Source: NuDat 3 (National Nuclear Data Center, Brookhaven; ENSDF evaluations), the
//! principal gamma lines rounded to the precision quoted in the clinical literature. F-18 is
//! a positron emitter: its line is the annihilation photon pair, 2 × 96.9 % β⁺ branch.
//! The *design line* is the highest principal line: it sets the septal penetration, and
//! collimators for the isotope are rated at it.

use serde::Serialize;

/// One photon line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Line {
    /// Photon energy, keV.
    pub energy_kev: f64,
    /// Photons per decay.
    pub yield_per_decay: f64,
}

/// An isotope of the table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Isotope {
    /// The name as written in a design file, e.g. `"Tc-99m"`.
    pub name: &'static str,
    /// Its principal lines, lowest energy first.
    pub lines: &'static [Line],
    /// Index in `lines` of the design line (the highest principal one).
    pub design_line: usize,
    /// Where the numbers come from.
    pub source: &'static str,
}

impl Isotope {
    /// The line the collimator is designed for.
    pub fn design(&self) -> Line {
        self.lines[self.design_line]
    }
}

const NUDAT: &str = "NuDat 3 (NNDC, ENSDF)";

const fn line(energy_kev: f64, yield_per_decay: f64) -> Line {
    Line {
        energy_kev,
        yield_per_decay,
    }
}

/// The table: Tc-99m, I-123, I-131, In-111, Lu-177, Ga-67, F-18.
pub const ISOTOPES: &[Isotope] = &[
    Isotope {
        name: "Tc-99m",
        lines: &[line(140.511, 0.89)],
        design_line: 0,
        source: NUDAT,
    },
    Isotope {
        name: "I-123",
        lines: &[line(158.97, 0.833)],
        design_line: 0,
        source: NUDAT,
    },
    Isotope {
        name: "I-131",
        lines: &[line(364.49, 0.815)],
        design_line: 0,
        source: NUDAT,
    },
    Isotope {
        name: "In-111",
        lines: &[line(171.28, 0.907), line(245.35, 0.941)],
        design_line: 1,
        source: NUDAT,
    },
    Isotope {
        name: "Lu-177",
        lines: &[line(112.95, 0.062), line(208.37, 0.104)],
        design_line: 1,
        source: NUDAT,
    },
    Isotope {
        name: "Ga-67",
        lines: &[line(93.31, 0.388), line(184.58, 0.214), line(300.22, 0.166)],
        design_line: 2,
        source: NUDAT,
    },
    Isotope {
        name: "F-18",
        lines: &[line(511.0, 1.937)],
        design_line: 0,
        source: "NuDat 3 (NNDC, ENSDF): 2 annihilation photons × 96.86 % β⁺",
    },
];

/// The isotope of this name (case-insensitive, `Tc99m` and `tc-99m` alike).
pub fn find(name: &str) -> Option<&'static Isotope> {
    let key = |s: &str| s.replace('-', "").to_ascii_lowercase();
    ISOTOPES.iter().find(|i| key(i.name) == key(name.trim()))
}

/// The names of the table, for messages.
pub fn names() -> String {
    ISOTOPES
        .iter()
        .map(|i| i.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_ignores_case_and_dash() {
        assert_eq!(find("tc99m").unwrap().name, "Tc-99m");
        assert_eq!(find("F-18").unwrap().design().energy_kev, 511.0);
        assert!(find("Co-57").is_none());
        for i in ISOTOPES {
            let e = i.design().energy_kev;
            assert!(i.lines.iter().all(|l| l.energy_kev <= e));
        }
    }
}
