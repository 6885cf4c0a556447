//! A LIGGGHTS 3.8 input deck: particles, materials, planar mesh walls with a
//! temperature and a linear motion, Hertz frictionless contacts, conduction,
//! and three stages (wall motion; damping to mechanical equilibrium; heat to
//! steady state), each ended by a residual test in the deck itself.

use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// One LIGGGHTS atom type (particles or a wall).
#[derive(Debug, Clone, PartialEq)]
pub struct DeckMaterial {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub conductivity_w_per_mk: f64,
    /// Heat capacity per unit mass (J/kgK), already scaled for the thermal stage.
    pub heat_capacity_j_per_kgk: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DeckParticle {
    pub position_m: [f64; 3],
    pub radius_m: f64,
    pub density_kg_per_m3: f64,
    /// Index into `Deck::materials`.
    pub material: usize,
}

/// A rectangular planar wall normal to `axis`, centred at `centre_m`, of
/// extents `size_m` along the axes (axis + 1) % 3 and (axis + 2) % 3.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckWall {
    pub name: String,
    pub axis: usize,
    pub centre_m: [f64; 3],
    pub size_m: [f64; 2],
    pub temperature_k: f64,
    /// Index into `Deck::materials` (the wall's own type).
    pub material: usize,
    /// Translation over the motion stage (m); the wall then stays.
    pub travel_m: [f64; 3],
}

/// Integration, damping and stopping of the three stages.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckStages {
    pub timestep_s: f64,
    pub restitution: f64,
    /// Global viscous damping F = -gamma v (kg/s), `fix viscous`.
    pub viscous_gamma: f64,
    pub move_steps: u64,
    /// Steps between residual checks.
    pub check_every: u64,
    pub mech_max_checks: u64,
    pub thermal_max_checks: u64,
    /// Stop when max |net force| / force_scale is below this.
    pub mech_tolerance: f64,
    pub force_scale_n: f64,
    /// Stop when max |net heat flow| / heat_scale is below this.
    pub thermal_tolerance: f64,
    pub heat_scale_w: f64,
}

/// A second thermal stage after the first one's dumps: the conductivities and
/// heat capacities of every type are redefined (e.g. as-is after calibrated
/// conduction) and the heat runs again to steady state from the first stage's
/// temperatures, on the same mechanical state. Its dumps carry `_<label>`.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondThermal {
    pub label: String,
    /// (conductivity, scaled heat capacity) per type, in `Deck::materials` order.
    pub conductivity_capacity: Vec<(f64, f64)>,
    pub heat_scale_w: f64,
    pub max_checks: u64,
}

/// Which motions the deck forbids: a straight chain, a plane, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Constraint {
    /// Forces in y and z zeroed every step (`fix setforce NULL 0 0`).
    Line,
    /// Force in z zeroed (`fix setforce NULL NULL 0`).
    Plane,
    None,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    pub title: String,
    pub box_lo_m: [f64; 3],
    pub box_hi_m: [f64; 3],
    pub materials: Vec<DeckMaterial>,
    pub particles: Vec<DeckParticle>,
    pub walls: Vec<DeckWall>,
    pub initial_temperature_k: f64,
    pub constraint: Constraint,
    pub stages: DeckStages,
    pub second_thermal: Option<SecondThermal>,
}

/// Numbers as LIGGGHTS reads them back bit for bit.
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// A decimal for `if` tests (LAMMPS's boolean parser is safest with plain decimals).
fn decimal(x: f64) -> String {
    format!("{x:.15}")
}

impl Deck {
    pub fn validate(&self) -> Result<()> {
        if self.particles.is_empty() {
            return Err(Error::invalid("particles", 0, "at least 1"));
        }
        if self.materials.is_empty() {
            return Err(Error::invalid("materials", 0, "at least 1"));
        }
        // LIGGGHTS reads `run N` as a 32-bit integer
        let st = &self.stages;
        for (name, v) in [("stages.move_steps", st.move_steps), ("stages.check_every", st.check_every)] {
            if v > i32::MAX as u64 {
                return Err(Error::invalid(name, v, "<= 2147483647 (LIGGGHTS's run N is a 32-bit integer)"));
            }
        }
        for (i, p) in self.particles.iter().enumerate() {
            if p.material >= self.materials.len() {
                return Err(Error::invalid(
                    &format!("particle {i} material"),
                    p.material,
                    "an index into materials",
                ));
            }
            if !(p.radius_m > 0.0 && p.radius_m.is_finite()) {
                return Err(Error::invalid(&format!("particle {i} radius"), p.radius_m, "> 0 m"));
            }
            for a in 0..3 {
                if !(self.box_lo_m[a] < p.position_m[a] && p.position_m[a] < self.box_hi_m[a]) {
                    return Err(Error::invalid(
                        &format!("particle {i} position[{a}]"),
                        p.position_m[a],
                        "inside the box",
                    ));
                }
            }
        }
        for w in &self.walls {
            if w.axis > 2 || w.material >= self.materials.len() {
                return Err(Error::invalid(
                    &format!("wall {} axis/material", w.name),
                    w.axis,
                    "axis 0..2, material an index",
                ));
            }
            if w.name.is_empty() || !w.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(Error::invalid("wall name", &w.name, "letters, digits, _"));
            }
            if !(w.size_m.iter().all(|&x| x > 0.0 && x.is_finite())) {
                return Err(Error::invalid(&format!("wall {} size", w.name), format!("{:?}", w.size_m), "> 0 m"));
            }
        }
        if let Some(t) = &self.second_thermal {
            if t.conductivity_capacity.len() != self.materials.len() {
                return Err(Error::invalid(
                    "second thermal stage types",
                    t.conductivity_capacity.len(),
                    &format!("one per material ({})", self.materials.len()),
                ));
            }
            if t.label.is_empty() || !t.label.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(Error::invalid("second thermal stage label", &t.label, "letters, digits, _"));
            }
        }
        let s = &self.stages;
        if s.timestep_s.is_nan() || s.timestep_s <= 0.0 || s.check_every == 0 {
            return Err(Error::invalid("timestep / check_every", s.timestep_s, "> 0"));
        }
        if !(0.0 < s.restitution && s.restitution <= 1.0) {
            return Err(Error::invalid("restitution", s.restitution, "(0, 1]"));
        }
        Ok(())
    }

    /// The `read_data` file: atom_style granular, `id type diameter density x y z`.
    pub fn data_file(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "LIGGGHTS data written by hotpress peer: {}\n", self.title);
        let _ = writeln!(s, "{} atoms\n{} atom types\n", self.particles.len(), self.materials.len());
        for (a, ax) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(s, "{} {} {ax}lo {ax}hi", num(self.box_lo_m[a]), num(self.box_hi_m[a]));
        }
        let _ = writeln!(s, "\nAtoms\n");
        for (i, p) in self.particles.iter().enumerate() {
            let [x, y, z] = p.position_m;
            let _ = writeln!(
                s,
                "{} {} {} {} {} {} {}",
                i + 1,
                p.material + 1,
                num(2.0 * p.radius_m),
                num(p.density_kg_per_m3),
                num(x),
                num(y),
                num(z)
            );
        }
        s
    }

    /// An ASCII STL of a wall: two triangles.
    pub fn stl(wall: &DeckWall) -> String {
        let (a, b) = ((wall.axis + 1) % 3, (wall.axis + 2) % 3);
        let (ha, hb) = (wall.size_m[0] / 2.0, wall.size_m[1] / 2.0);
        let corner = |sa: f64, sb: f64| {
            let mut v = wall.centre_m;
            v[a] += sa * ha;
            v[b] += sb * hb;
            v
        };
        let (p0, p1, p2, p3) = (corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0));
        let mut n = [0.0; 3];
        n[wall.axis] = 1.0;
        let mut s = format!("solid {}\n", wall.name);
        for tri in [[p0, p1, p2], [p0, p2, p3]] {
            let _ = writeln!(s, " facet normal {} {} {}\n  outer loop", n[0], n[1], n[2]);
            for v in tri {
                let _ = writeln!(s, "   vertex {} {} {}", num(v[0]), num(v[1]), num(v[2]));
            }
            let _ = writeln!(s, "  endloop\n endfacet");
        }
        let _ = writeln!(s, "endsolid {}", wall.name);
        s
    }

    /// The input script (`in.liggghts`).
    pub fn input(&self) -> String {
        let st = &self.stages;
        let nt = self.materials.len();
        let per_type = |f: &dyn Fn(&DeckMaterial) -> f64| self.materials.iter().map(|m| num(f(m))).collect::<Vec<_>>().join(" ");
        let mut s = String::new();
        let w = &mut s;
        let _ = writeln!(w, "# LIGGGHTS 3.8 deck written by `hotpress peer liggghts`: {}", self.title);
        let _ = writeln!(
            w,
            "# Stages: 1 wall motion, 2 damping to mechanical equilibrium, 3 heat to steady state."
        );
        let _ = writeln!(
            w,
            "# Lines starting HOTPRESS_STAGE in the log mark the stages for the run driver.\n"
        );
        let _ = writeln!(
            w,
            "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes"
        );
        let _ = writeln!(
            w,
            "units si\n# our walls are rigid: wall types carry a Young's modulus far above 1 GPa\nhard_particles yes\nprocessors 1 1 1"
        );
        let _ = writeln!(w, "read_data particles.data");
        let rmin = self.particles.iter().map(|p| p.radius_m).fold(f64::INFINITY, f64::min);
        let _ = writeln!(w, "neighbor {} bin\nneigh_modify delay 0\n", num(0.2 * rmin));
        let _ = writeln!(
            w,
            "fix m_E all property/global youngsModulus peratomtype {}",
            per_type(&|m| m.youngs_modulus_pa)
        );
        let _ = writeln!(
            w,
            "fix m_nu all property/global poissonsRatio peratomtype {}",
            per_type(&|m| m.poisson_ratio)
        );
        let pairs = |v: f64| vec![num(v); nt * nt].join(" ");
        let _ = writeln!(
            w,
            "fix m_e all property/global coefficientRestitution peratomtypepair {nt} {}",
            pairs(st.restitution)
        );
        let _ = writeln!(w, "# frictionless (tangential no_history with mu = 0)");
        let _ = writeln!(
            w,
            "fix m_mu all property/global coefficientFriction peratomtypepair {nt} {}",
            pairs(0.0)
        );
        let _ = writeln!(
            w,
            "fix m_k all property/global thermalConductivity peratomtype {}",
            per_type(&|m| m.conductivity_w_per_mk)
        );
        let _ = writeln!(
            w,
            "fix m_c all property/global thermalCapacity peratomtype {}\n",
            per_type(&|m| m.heat_capacity_j_per_kgk)
        );
        let _ = writeln!(
            w,
            "pair_style gran model hertz tangential no_history\npair_coeff * *\ntimestep {}\n",
            num(st.timestep_s)
        );
        let _ = writeln!(
            w,
            "fix heat all heat/gran/conduction initial_temperature {}",
            num(self.initial_temperature_k)
        );
        for wall in &self.walls {
            let _ = writeln!(
                w,
                "fix w_{0} all mesh/surface/stress file wall_{0}.stl type {1} temperature {2}",
                wall.name,
                wall.material + 1,
                num(wall.temperature_k)
            );
        }
        if !self.walls.is_empty() {
            let names: Vec<String> = self.walls.iter().map(|x| format!("w_{}", x.name)).collect();
            let _ = writeln!(
                w,
                "fix walls all wall/gran model hertz tangential no_history mesh n_meshes {} meshes {}",
                names.len(),
                names.join(" ")
            );
        }
        let _ = writeln!(w, "fix integrate all nve/sphere");
        match self.constraint {
            Constraint::Line => {
                let _ = writeln!(w, "# a straight chain: no force across the line, so it cannot buckle");
                let _ = writeln!(w, "fix line all setforce NULL 0.0 0.0");
            }
            Constraint::Plane => {
                let _ = writeln!(w, "fix plane all setforce NULL NULL 0.0");
            }
            Constraint::None => {}
        }
        if st.viscous_gamma > 0.0 {
            let _ = writeln!(w, "fix damp all viscous {}", num(st.viscous_gamma));
        }
        let _ = writeln!(
            w,
            "\nvariable fnorm atom sqrt(fx*fx+fy*fy+fz*fz)\ncompute fmax all reduce max v_fnorm"
        );
        let _ = writeln!(w, "variable qabs atom abs(f_heatFlux)\ncompute qmax all reduce max v_qabs");
        let _ = writeln!(
            w,
            "variable rF equal c_fmax/{}\nvariable rQ equal c_qmax/{}",
            num(st.force_scale_n),
            num(st.heat_scale_w)
        );
        let wall_cols: String = self
            .walls
            .iter()
            .map(|x| format!(" f_w_{0}[1] f_w_{0}[2] f_w_{0}[3]", x.name))
            .collect();
        let _ = writeln!(
            w,
            "thermo_style custom step cpu ke v_rF v_rQ{wall_cols}\nthermo {}\nthermo_modify norm no lost error\n",
            st.check_every
        );

        let _ = writeln!(
            w,
            "# per-contact output for the final dumps (LIGGGHTS wants these before the first run)"
        );
        let _ = writeln!(w, "compute pairs all pair/gran/local id force contactArea heatFlux");
        if !self.walls.is_empty() {
            let _ = writeln!(w, "compute wl all wall/gran/local id force contactArea heatFlux");
        }
        let _ = writeln!(w);
        let _ = writeln!(w, "# stage 1: wall motion");
        let mut moving = Vec::new();
        for wall in self.walls.iter().filter(|x| x.travel_m != [0.0; 3]) {
            let dur = st.move_steps as f64 * st.timestep_s;
            let v = wall.travel_m.map(|t| t / dur);
            let _ = writeln!(
                w,
                "fix mv_{0} all move/mesh mesh w_{0} linear {1} {2} {3}",
                wall.name,
                num(v[0]),
                num(v[1]),
                num(v[2])
            );
            moving.push(wall.name.clone());
        }
        let _ = writeln!(w, "print \"HOTPRESS_STAGE move begin\"\nrun {}", st.move_steps);
        for m in &moving {
            let _ = writeln!(w, "unfix mv_{m}");
        }
        let _ = writeln!(
            w,
            "# a full set-up after unfix: the loops below skip it (pre no), and a stale fix list crashes"
        );
        let _ = writeln!(w, "run 0 post no\nprint \"HOTPRESS_STAGE move end\"\n");
        let _ = writeln!(w, "# stage 2: mechanical equilibrium, max |f_i| / F_scale < tolerance");
        converge_loop(w, "mech", "im", "mech", "rF", st.mech_max_checks, st.check_every, st.mech_tolerance);
        let _ = writeln!(w, "print \"HOTPRESS_STAGE mech end rF ${{rF}}\"\n");
        let _ = writeln!(w, "# stage 3: thermal steady state, max |q_i| / Q_scale < tolerance");
        converge_loop(
            w,
            "thermal",
            "it",
            "heat",
            "rQ",
            st.thermal_max_checks,
            st.check_every,
            st.thermal_tolerance,
        );
        let _ = writeln!(w, "print \"HOTPRESS_STAGE thermal end rQ ${{rQ}} rF ${{rF}}\"\n");
        self.final_dumps(w, "");
        if let Some(t) = &self.second_thermal {
            let _ = writeln!(
                w,
                "\n# stage 4: the same mechanical state, conduction '{}': new conductivities and capacities",
                t.label
            );
            let ks: Vec<String> = t.conductivity_capacity.iter().map(|c| num(c.0)).collect();
            let cs: Vec<String> = t.conductivity_capacity.iter().map(|c| num(c.1)).collect();
            let _ = writeln!(w, "fix m_k all property/global thermalConductivity peratomtype {}", ks.join(" "));
            let _ = writeln!(w, "fix m_c all property/global thermalCapacity peratomtype {}", cs.join(" "));
            let _ = writeln!(w, "variable rQ equal c_qmax/{}", num(t.heat_scale_w));
            let _ = writeln!(
                w,
                "# a full set-up so that the heat fixes read the redefined properties\nrun 0 post no"
            );
            converge_loop(
                w,
                "thermal2",
                "it2",
                "heat2",
                "rQ",
                t.max_checks,
                st.check_every,
                st.thermal_tolerance,
            );
            let _ = writeln!(w, "print \"HOTPRESS_STAGE thermal2 end rQ ${{rQ}} rF ${{rF}}\"\n");
            self.final_dumps(w, &format!("_{}", t.label));
        }
        let _ = writeln!(w, "print \"HOTPRESS_STAGE done\"");
        s
    }

    /// Dumps of the final state: `atoms{suffix}.dump`, `pairs{suffix}.dump`, `walls{suffix}.dump`.
    fn final_dumps(&self, w: &mut String, suffix: &str) {
        let _ = writeln!(
            w,
            "# final state: atoms and contacts (wall/gran/local is evaluated alone: it adds the"
        );
        let _ = writeln!(w, "# wall heat to the per-atom heat flux a second time on the step it runs)");
        let _ = writeln!(
            w,
            "dump atoms{suffix} all custom 1 atoms{suffix}.dump id type x y z radius f_Temp[0] f_heatFlux[0] fx fy fz vx vy vz"
        );
        let _ = writeln!(
            w,
            "dump pairs{suffix} all local 1 pairs{suffix}.dump {}",
            (1..=8).map(|i| format!("c_pairs[{i}]")).collect::<Vec<_>>().join(" ")
        );
        let _ = writeln!(
            w,
            "dump_modify atoms{suffix} format \"%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\""
        );
        let local_format = format!("\"{}\"", ["%.17g"; 8].join(" "));
        let _ = writeln!(w, "dump_modify pairs{suffix} format {local_format}");
        let _ = writeln!(w, "run 0\nundump atoms{suffix}\nundump pairs{suffix}");
        if !self.walls.is_empty() {
            let _ = writeln!(
                w,
                "dump walls{suffix} all local 1 walls{suffix}.dump {}",
                (1..=8).map(|i| format!("c_wl[{i}]")).collect::<Vec<_>>().join(" ")
            );
            let _ = writeln!(w, "dump_modify walls{suffix} format {local_format}");
            let _ = writeln!(w, "run 0\nundump walls{suffix}");
        }
    }

    /// Writes `in.liggghts`, `particles.data` and one STL per wall into `dir`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        self.validate()
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()))?;
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("in.liggghts"), self.input())?;
        std::fs::write(dir.join("particles.data"), self.data_file())?;
        for wall in &self.walls {
            std::fs::write(dir.join(format!("wall_{}.stl", wall.name)), Self::stl(wall))?;
        }
        Ok(())
    }
}

/// A stage that runs `check_every` steps at a time until the residual
/// variable `residual` (e.g. rF = max |f_i| / F_scale) is below `tolerance`,
/// at most `max_checks` times; `stage` names it in the HOTPRESS_STAGE
/// markers, `counter` and `label` are its LIGGGHTS loop variable and label.
#[allow(clippy::too_many_arguments)]
fn converge_loop(
    w: &mut String,
    stage: &str,
    counter: &str,
    label: &str,
    residual: &str,
    max_checks: u64,
    check_every: u64,
    tolerance: f64,
) {
    let _ = writeln!(
        w,
        "print \"HOTPRESS_STAGE {stage} begin\"\nvariable {counter} loop {max_checks}\nlabel {label}"
    );
    let _ = writeln!(w, "run {check_every} pre no post no");
    let _ = writeln!(
        w,
        "if \"${{{residual}}} < {}\" then \"jump SELF {label}_done\"\nnext {counter}\njump SELF {label}\nlabel {label}_done",
        decimal(tolerance)
    );
}
