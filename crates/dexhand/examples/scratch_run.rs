use dexhand::sim::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = dexhand::model::builtin::shadow_hand();
    let kind = ScenarioKind::from_name(&args[1]).unwrap();
    let mut s = ScenarioSettings::default();
    if args.len() > 2 {
        s.duration = Some(args[2].parse().unwrap());
    }
    if args.len() > 3 {
        s.loop_settings.plant_dt = args[3].parse().unwrap();
    }
    if let Ok(v) = std::env::var("HYB") {
        s.loop_settings.hybrid = match v.as_str() {
            "pos" => HybridMode::Position,
            "torque" => HybridMode::Torque(Default::default()),
            _ => s.loop_settings.hybrid,
        };
    }
    if let Ok(v) = std::env::var("OUTER") {
        s.loop_settings.outer_sample = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("DAMP") {
        s.loop_settings.contact.damping = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("KC") {
        s.loop_settings.joint_correction_gain = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("BL") {
        for m in &mut s.loop_settings.actuation.motors {
            m.backlash.half_width = v.parse().unwrap();
        }
    }
    if let Ok(v) = std::env::var("FB") {
        if v == "joint" {
            s.loop_settings.position_feedback = PositionFeedback::Joint;
        }
    }
    if let Ok(v) = std::env::var("KI") {
        if let HybridMode::Force(ref mut p) = s.loop_settings.hybrid {
            p.ki = v.parse().unwrap();
        }
    }
    if let Ok(v) = std::env::var("KP") {
        if let HybridMode::Force(ref mut p) = s.loop_settings.hybrid {
            p.kp = v.parse().unwrap();
        }
    }
    if let Ok(v) = std::env::var("KD") {
        if let HybridMode::Force(ref mut p) = s.loop_settings.hybrid {
            p.kd = v.parse().unwrap();
        }
    }
    let out = run_scenario(&model, kind, &s).unwrap();
    println!("{}", serde_json::to_string_pretty(&out.summary).unwrap());
    {
        let st = &out.state;
        let ie = st.names.iter().position(|x| x == "ik_error").unwrap();
        let r = st.columns[0].len() - 1;
        println!("ik_error end {}", st.columns[ie][r]);
        let mo = &out.motors;
        for m in dexhand::sim::MOTOR_NAMES {
            let a = mo
                .names
                .iter()
                .position(|x| *x == format!("{m}_ref"))
                .unwrap();
            println!(
                "{m}: ref {:.4} theta {:.4} joint {:.4} i {:.4} u {:.3} off {:.4} load {:.4}",
                mo.columns[a][r],
                mo.columns[a + 1][r],
                mo.columns[a + 2][r],
                mo.columns[a + 3][r],
                mo.columns[a + 4][r],
                mo.columns[a + 5][r],
                mo.columns[a + 6][r]
            );
        }
    }
    let tips = &out.tips;
    let idx = |n: &str| tips.names.iter().position(|x| x == n).unwrap();
    let rows = tips.columns[0].len();
    for r in (0..rows).step_by(rows / 25 + 1) {
        print!("t={:.3}", tips.columns[0][r]);
        for tip in ["fftip", "mftip", "rftip", "thtip"] {
            print!(
                " | {} e={:.4} F={:.3} gap={:.4}",
                tip,
                tips.columns[idx(&format!("{tip}_error"))][r],
                tips.columns[idx(&format!("{tip}_force"))][r],
                tips.columns[idx(&format!("{tip}_gap"))][r]
            );
        }
        let st = &out.state;
        let ki = st.names.iter().position(|x| x == "knob_angle").unwrap();
        println!(" knob={:.3}", st.columns[ki][r]);
    }
}
#[allow(dead_code)]
fn dummy() {}
