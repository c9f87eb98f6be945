//! The text form of the damping rules and the per-method options (`damping`, `k`) that the
//! CLI and the Python bindings share.

use dexhand::ik::{
    DampingRule, ExtendedSvd, IkError, IkMethod, IkSolver, ReducedVariant, UnknownMethod,
};
use dexhand::InputError;

#[test]
fn every_damping_rule_parses_to_its_variant_and_values() {
    assert_eq!(
        DampingRule::parse("fixed:0.02").unwrap(),
        DampingRule::Fixed { lambda: 0.02 }
    );
    assert_eq!(
        DampingRule::parse("condition:50").unwrap(),
        DampingRule::MaxCondition { kappa_max: 50.0 }
    );
    assert_eq!(
        DampingRule::parse("joint-change:0.3").unwrap(),
        DampingRule::MaxJointChange {
            max_joint_change: 0.3
        }
    );
    assert_eq!(
        DampingRule::parse("smallest: 0.1").unwrap(),
        DampingRule::SmallestSingular {
            max_joint_change: 0.1
        }
    );
    assert_eq!(
        DampingRule::parse("relative-error:0.25").unwrap(),
        DampingRule::MaxRelativeError {
            max_relative_error: 0.25
        }
    );
    assert_eq!(
        DampingRule::parse("nakamura:0.01,0.05").unwrap(),
        DampingRule::NakamuraChiaverini {
            epsilon: 0.01,
            lambda_max: 0.05
        }
    );
    // every advertised name is known to the parser
    for name in DampingRule::NAMES {
        let err = DampingRule::parse(name).unwrap_err();
        assert!(!err.to_string().contains("unknown rule"), "{name}: {err}");
    }
}

#[test]
fn malformed_or_out_of_range_damping_is_a_typed_error() {
    for text in [
        "magic:1",
        "fixed",
        "fixed:x",
        "nakamura:0.1",
        "nakamura:a,b",
    ] {
        assert!(
            matches!(DampingRule::parse(text), Err(InputError::Parse { .. })),
            "{text}"
        );
    }
    for text in [
        "condition:0.5",
        "fixed:-1",
        "fixed:nan",
        "relative-error:1.5",
    ] {
        assert!(
            matches!(DampingRule::parse(text), Err(InputError::OutOfRange { .. })),
            "{text}"
        );
    }
}

#[test]
fn damping_applies_to_the_dls_methods_only() {
    let rule = DampingRule::Fixed { lambda: 0.05 };
    let mut dls = IkMethod::from_name("dls").unwrap();
    dls.set_damping(rule).unwrap();
    assert!(matches!(dls, IkMethod::Dls { rule: r, .. } if r == rule));
    let mut values = IkMethod::from_name("dls-values").unwrap();
    values.set_damping(rule).unwrap();
    assert!(matches!(values, IkMethod::DlsPerValue { rule: r, .. } if r == rule));
    let mut sdls = IkMethod::from_name("sdls").unwrap();
    assert!(matches!(
        sdls.set_damping(rule),
        Err(InputError::NotApplicable {
            option: "damping",
            ..
        })
    ));
    assert_eq!(sdls, IkMethod::Sdls);
    // an invalid rule is refused before it is stored
    let before = dls;
    assert!(dls
        .set_damping(DampingRule::MaxCondition { kappa_max: 0.5 })
        .is_err());
    assert_eq!(dls, before);
}

#[test]
fn k_applies_to_the_estimating_methods_only() {
    for name in IkMethod::NAMES {
        let mut m = IkMethod::from_name(name).unwrap();
        let result = m.set_iterations(7);
        let iterations = match m {
            IkMethod::Dls { iterations, .. }
            | IkMethod::DlsPerValue { iterations, .. }
            | IkMethod::ReducedSdls { iterations, .. }
            | IkMethod::ExtendedSdls {
                svd: ExtendedSvd::Estimated { iterations } | ExtendedSvd::Reduced { iterations, .. },
                ..
            } => Some(iterations),
            _ => None,
        };
        match iterations {
            Some(k) => {
                assert!(result.is_ok(), "{name}");
                assert_eq!(k, 7, "{name}");
            }
            None => assert!(
                matches!(result, Err(InputError::NotApplicable { option: "k", .. })),
                "{name}"
            ),
        }
    }
    let mut dls = IkMethod::from_name("dls").unwrap();
    assert!(matches!(
        dls.set_iterations(0),
        Err(InputError::OutOfRange { .. })
    ));
}

#[test]
fn settings_reject_a_negative_or_nan_restart_threshold() {
    use dexhand::ik::IkSettings;
    for bad in [f64::NAN, -1e-3, f64::INFINITY] {
        let s = IkSettings {
            restart_below: bad,
            ..IkSettings::default()
        };
        assert!(
            matches!(
                s.validate(),
                Err(InputError::OutOfRange(dexhand::error::OutOfRange {
                    name: "restart_below",
                    ..
                }))
            ),
            "{bad}"
        );
    }
    assert!(IkSettings {
        restart_below: 0.0,
        ..IkSettings::default()
    }
    .validate()
    .is_ok());
}

#[test]
fn every_method_name_round_trips_through_display_and_from_str() {
    for name in IkMethod::NAMES {
        let m: IkMethod = name.parse().unwrap();
        assert_eq!(m.to_string(), name);
        assert_eq!(m.name(), name);
        assert_eq!(m.to_string().parse::<IkMethod>().unwrap(), m, "{name}");
        assert_eq!(IkMethod::from_name(name), Some(m));
        // the name the CLI prints (its solver's name) is the same
        assert_eq!(m.build().unwrap().name(), name);
    }
    assert_eq!(IkMethod::default(), IkMethod::Sdls);
    assert_eq!(IkMethod::default().to_string(), "sdls");
    // the parameters are not part of the name: it parses back to the defaults
    let mut m: IkMethod = "reduced-sdls-exact".parse().unwrap();
    m.set_iterations(7).unwrap();
    assert_eq!(m.to_string(), "reduced-sdls-exact");
    assert_eq!(
        m.to_string().parse::<IkMethod>().unwrap(),
        IkMethod::ReducedSdls {
            variant: ReducedVariant::Exact,
            iterations: 3
        }
    );
    let reduced_esdls: IkMethod = "reduced-esdls".parse().unwrap();
    assert!(matches!(
        reduced_esdls,
        IkMethod::ExtendedSdls {
            svd: ExtendedSvd::Reduced { .. },
            ..
        }
    ));
}

#[test]
fn an_unknown_method_name_is_a_typed_error_listing_the_known_names() {
    for text in ["nope", "", "SDLS", " sdls", "reduced_sdls"] {
        let err = text.parse::<IkMethod>().unwrap_err();
        assert_eq!(
            err,
            UnknownMethod {
                name: text.to_string()
            }
        );
        assert_eq!(err.known(), IkMethod::NAMES);
        let message = err.to_string();
        assert!(message.contains(&format!("'{text}'")), "{message}");
        for name in IkMethod::NAMES {
            assert!(message.contains(name), "{message} lacks {name}");
        }
        assert_eq!(IkMethod::from_name(text), None);
        // it converts into the library's input and IK errors
        let input: InputError = err.clone().into();
        assert!(
            matches!(&input, InputError::Parse { what: "IK method", text: t, reason }
                if t == text && reason.contains("reduced-esdls")),
            "{input}"
        );
        assert!(matches!(
            IkError::from(err),
            IkError::Input(InputError::Parse { .. })
        ));
    }
}
