//! Boundary combinations of the rod (the options the multiscale coupling
//! uses), heat balance, warm starts, bad input and out-of-domain states.

use approx::assert_relative_eq;
use hotpress::chain::ChainSpec;
use hotpress::continuum::{EndCondition, Mechanical, Rod, RodBoundary, RodSpec, Thermal};
use hotpress::effective::{AlphaForm, ExpansionModel, Packing, PackingDefinition};
use hotpress::Material;

fn spec(m: Material, model: ExpansionModel) -> RodSpec {
    RodSpec::for_chain(&ChainSpec::new(m, 20, 3.175e-3), 64, model)
}

fn end(mechanical: Mechanical, thermal: Thermal) -> EndCondition {
    EndCondition { mechanical, thermal }
}

const MODELS: [ExpansionModel; 5] = [
    ExpansionModel::Conventional,
    ExpansionModel::Improved(AlphaForm::Approx),
    ExpansionModel::Improved(AlphaForm::Full),
    ExpansionModel::Improved(AlphaForm::FirstOrder),
    ExpansionModel::Fitted(11e-6),
];

#[test]
fn prescribed_force_gives_back_the_displacement_that_produced_it() {
    for model in MODELS {
        for packing in [PackingDefinition::Reference, PackingDefinition::Compacted] {
            let mut s = spec(Material::ss304(), model);
            s.packing = Packing {
                definition: packing,
                coordination: 6.0,
            };
            let d = 0.01 * s.length_m;
            let (tl, tr) = (293.0, 1093.0);
            let base = RodBoundary::strain(&s, 0.01, tl, tr);
            let r0 = Rod::new(s.clone()).unwrap().solve(&base).unwrap();
            let f = r0.right.force_n;
            // right end given the force: its displacement must come back
            let bc = RodBoundary {
                left: base.left,
                right: end(Mechanical::Force(f), Thermal::Temperature(tr)),
            };
            let r1 = Rod::new(s.clone()).unwrap().solve(&bc).unwrap();
            // the Newton tolerance is 1e-12 on the scaled residual; the packing fixed point 1e-14
            assert_relative_eq!(r1.right.displacement_m, d, max_relative = 1e-9);
            // left end given the force, right end the displacement: the left end stays at 0
            let bc = RodBoundary {
                left: end(Mechanical::Force(f), Thermal::Temperature(tl)),
                right: base.right,
            };
            let r2 = Rod::new(s.clone()).unwrap().solve(&bc).unwrap();
            assert!(
                r2.left.displacement_m.abs() <= 1e-9 * d,
                "{model:?} {packing:?}: {}",
                r2.left.displacement_m
            );
            // a prescribed heat flow gives back the temperature that produced it
            let q = r0.right.heat_flow_w;
            let bc = RodBoundary {
                left: base.left,
                right: end(Mechanical::Displacement(d), Thermal::HeatFlow(q)),
            };
            let r3 = Rod::new(s.clone()).unwrap().solve(&bc).unwrap();
            assert_relative_eq!(r3.right.temperature_k, tr, max_relative = 1e-9);
            assert_relative_eq!(r3.stress_pa, r0.stress_pa, max_relative = 1e-9);
            assert!(r3.newton_iterations <= 12, "{model:?}: {} iterations", r3.newton_iterations);
            // and at the left end (heat out of the left end = heat_flow_w)
            let bc = RodBoundary {
                left: end(Mechanical::Displacement(0.0), Thermal::HeatFlow(r0.left.heat_flow_w)),
                right: base.right,
            };
            let r4 = Rod::new(s.clone()).unwrap().solve(&bc).unwrap();
            assert_relative_eq!(r4.left.temperature_k, tl, max_relative = 1e-9);
        }
    }
}

#[test]
fn heat_balance_and_end_outputs() {
    for model in MODELS {
        let s = spec(Material::aluminium(), model);
        let r = Rod::new(s.clone())
            .unwrap()
            .solve(&RodBoundary::strain(&s, 0.02, 600.0, 300.0))
            .unwrap();
        // steady: what leaves one end enters the other (exact up to round-off)
        assert_relative_eq!(
            r.left.heat_flow_w + r.right.heat_flow_w,
            0.0,
            epsilon = 1e-12 * r.left.heat_flow_w.abs()
        );
        // hot left end: heat flows left to right, heat_flow_w (right -> left) is negative
        assert!(r.heat_flow_w < 0.0 && r.left.heat_flow_w < 0.0);
        assert_relative_eq!(r.left.force_n, r.stress_pa * s.area_m2, max_relative = 1e-15);
        assert_relative_eq!(r.left.force_n, r.right.force_n, max_relative = 1e-15);
        assert_eq!(r.nodes.len(), 65);
        assert_relative_eq!(r.strain, 0.02, max_relative = 1e-9);
    }
}

#[test]
fn warm_start_reaches_the_same_state() {
    let s = spec(Material::ss304(), ExpansionModel::Improved(AlphaForm::Approx));
    let mut rod = Rod::new(s.clone()).unwrap();
    let mut last = None;
    for k in 1..=10 {
        last = Some(
            rod.solve(&RodBoundary::strain(&s, 0.002 * k as f64, 293.0, 293.0 + 60.0 * k as f64))
                .unwrap(),
        );
    }
    // a saved state restores the same next solve
    let saved = rod.state();
    let a = rod.solve(&RodBoundary::strain(&s, 0.03, 293.0, 993.0)).unwrap();
    let mut other = Rod::new(s.clone()).unwrap();
    other.set_state(saved).unwrap();
    let b = other.solve(&RodBoundary::strain(&s, 0.03, 293.0, 993.0)).unwrap();
    assert_eq!(a.stress_pa, b.stress_pa);
    assert_eq!(a.newton_iterations, b.newton_iterations);
    let mut small = s.clone();
    small.cells = 3;
    assert!(Rod::new(small)
        .unwrap()
        .set_state(rod.state())
        .unwrap_err()
        .to_string()
        .contains("state"));
    let cold = Rod::new(s.clone())
        .unwrap()
        .solve(&RodBoundary::strain(&s, 0.02, 293.0, 893.0))
        .unwrap();
    assert_relative_eq!(last.unwrap().stress_pa, cold.stress_pa, max_relative = 1e-10);
}

#[test]
fn bad_input_names_the_field() {
    let s = spec(Material::ss304(), ExpansionModel::Conventional);
    let mut bad = s.clone();
    bad.cells = 0;
    assert!(Rod::new(bad).unwrap_err().to_string().contains("cells"));
    let mut bad = s.clone();
    bad.expansion = ExpansionModel::Fitted(f64::NAN);
    assert!(Rod::new(bad).unwrap_err().to_string().contains("alpha"));
    let mut bad = s.clone();
    bad.packing.coordination = -1.0;
    assert!(Rod::new(bad).unwrap_err().to_string().contains("coordination"));
    let mut rod = Rod::new(s.clone()).unwrap();
    let t = |v| end(Mechanical::Displacement(0.0), Thermal::Temperature(v));
    let e = rod
        .solve(&RodBoundary {
            left: end(Mechanical::Force(1.0), Thermal::Temperature(300.0)),
            right: end(Mechanical::Force(1.0), Thermal::Temperature(300.0)),
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("boundary.mechanical"), "{e}");
    let e = rod
        .solve(&RodBoundary {
            left: end(Mechanical::Displacement(0.0), Thermal::HeatFlow(1.0)),
            right: end(Mechanical::Displacement(0.0), Thermal::HeatFlow(1.0)),
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("boundary.thermal"), "{e}");
    let e = rod
        .solve(&RodBoundary {
            left: end(Mechanical::Force(-5.0), Thermal::Temperature(300.0)),
            right: t(300.0),
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("left.force") && e.contains("tension"), "{e}");
    let e = rod
        .solve(&RodBoundary {
            left: t(f64::NAN),
            right: t(300.0),
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("left.temperature"), "{e}");
}

#[test]
fn out_of_domain_states_are_errors_or_flags_never_nan() {
    // 5.26 needs 1 - alpha theta > 0: teflon at theta = 4500 K has alpha theta = 1.125
    let s = spec(Material::teflon(), ExpansionModel::Improved(AlphaForm::Approx));
    let e = Rod::new(s.clone())
        .unwrap()
        .solve(&RodBoundary::strain(&s, 0.01, 293.0, 4793.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("5.26") && e.contains("1 - alpha"), "{e}");
    // the other models compute it and flag the temperature
    let s = spec(Material::teflon(), ExpansionModel::Conventional);
    let r = Rod::new(s.clone())
        .unwrap()
        .solve(&RodBoundary::strain(&s, 0.01, 293.0, 1493.0))
        .unwrap();
    assert!(r.stress_pa.is_finite() && r.warnings.iter().any(|w| w.kind == "temperature"));
    // walls pulled apart: tension, the bed loses contact; stress and heat are 0, flagged
    for model in MODELS {
        let s = spec(Material::ss304(), model);
        let r = Rod::new(s.clone())
            .unwrap()
            .solve(&RodBoundary::strain(&s, -0.01, 293.0, 393.0))
            .unwrap();
        assert!(!r.contact && r.stress_pa == 0.0 && r.heat_flow_w == 0.0, "{model:?}");
        assert!(r.nodes.iter().all(|n| n.displacement_m.is_finite() && n.temperature_k.is_finite()));
        assert!(r.warnings.iter().any(|w| w.kind == "no-contact"));
    }
    // a heat flow too large for the rod's conductance would need T < 0 K
    let s = spec(Material::ss304(), ExpansionModel::Conventional);
    let bc = RodBoundary {
        left: end(Mechanical::Displacement(0.0), Thermal::HeatFlow(1e4)),
        right: end(Mechanical::Displacement(0.01 * s.length_m), Thermal::Temperature(300.0)),
    };
    let e = Rod::new(s.clone()).unwrap().solve(&bc).unwrap_err().to_string();
    assert!(e.contains("heat_flow") && e.contains("0 K"), "{e}");
    // a large compaction is computed and flagged as outside a << R
    let s = spec(Material::teflon(), ExpansionModel::Conventional);
    let r = Rod::new(s.clone())
        .unwrap()
        .solve(&RodBoundary::strain(&s, 0.2, 293.0, 293.0))
        .unwrap();
    assert!(r.warnings.iter().any(|w| w.kind == "contact-radius"), "{:?}", r.warnings);
}
