//! Choosing the log's channels (`settings.channels`): only the named fields are recorded,
//! a field left out costs no memory, and the run itself is unchanged.

mod common;

use common::paper_step;
use slung_core::control::{AdaptiveConfig, MsscConfig};
use slung_core::{ControllerSpec, RunConfig, SimSettings, Simulation, SlungError};

fn closed_loop(channels: Option<&[&str]>) -> RunConfig {
    paper_step(
        ControllerSpec::Mssc(MsscConfig {
            adaptive: Some(AdaptiveConfig::default()),
            ..MsscConfig::default()
        }),
        SimSettings {
            duration: 1.0,
            log_every: 3,
            channels: channels.map(|c| c.iter().map(|s| s.to_string()).collect()),
            ..SimSettings::default()
        },
    )
}

#[test]
fn only_the_chosen_fields_are_recorded_and_they_equal_the_full_logs() {
    let all = Simulation::new(closed_loop(None)).unwrap().run().unwrap();
    let chosen = ["swing", "sliding", "reference"];
    let some = Simulation::new(closed_loop(Some(&chosen)))
        .unwrap()
        .run()
        .unwrap();
    let names: Vec<&str> = some.log.specs().iter().map(|s| s.name).collect();
    // Declaration order, with time always first.
    assert_eq!(names, ["time", "swing", "reference", "sliding"]);
    for name in names {
        assert_eq!(
            some.log.field(name).unwrap().data,
            all.log.field(name).unwrap().data,
            "{name}"
        );
    }
    assert_eq!(some.final_state, all.final_state);
    assert_eq!(some.log.len(), all.log.len());
    assert!(all.log.specs().len() > 15);
}

#[test]
fn the_memory_bound_counts_only_the_chosen_fields() {
    let all = Simulation::new(closed_loop(None)).unwrap();
    let some = Simulation::new(closed_loop(Some(&["position", "tension"]))).unwrap();
    let rows = all.log_rows();
    assert_eq!(rows, some.log_rows());
    // time (1) + position (3) + tension (1) values per row.
    assert_eq!(some.memory_bytes(), rows * 5 * 8);
    let width: usize = all.log_fields().iter().map(|f| f.width()).sum();
    assert_eq!(all.memory_bytes(), rows * width * 8);
    // A run whose whole log would not fit passes once it records fewer channels.
    let limited = |channels| {
        let mut config = closed_loop(channels);
        config.settings.max_log_bytes = rows * 5 * 8;
        Simulation::new(config).unwrap().keep_log_in_memory()
    };
    assert!(limited(None).is_err());
    limited(Some(&["position", "tension"])).unwrap();
}

#[test]
fn an_unknown_channel_is_refused_naming_it_and_listing_the_known_ones() {
    let err = Simulation::new(closed_loop(Some(&["swing", "postion"])))
        .err()
        .expect("refused");
    match err {
        SlungError::InvalidParameter {
            name,
            value,
            expected,
        } => {
            assert_eq!(name, "settings.channels[1]");
            assert_eq!(value, "'postion'");
            for known in ["time", "position", "swing", "sliding", "adaptive_gain"] {
                assert!(expected.contains(known), "{expected}");
            }
        }
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

#[test]
fn no_channel_but_time_is_a_valid_choice() {
    let out = Simulation::new(closed_loop(Some(&[])))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(out.log.specs().len(), 1);
    assert_eq!(out.log.len(), 335);
}
