//! How the controllers and the network are wired: which controller output feeds which
//! network input and back, for each fidelity.

/// How `n` DgController instances (`controllers`, in string order) connect to a network
/// instance: `(from, to)` pairs of `instance.variable`, for both fidelities (wired once, the
/// fidelity can then be switched by the `fidelity` parameters alone).
pub fn connections(controllers: &[String], network: &str) -> Vec<(String, String)> {
    wiring(
        controllers,
        network,
        &["V_ref", "theta", "omega", "v_ref"],
        &BACK_ALL,
    )
}

/// The connections that a fidelity uses (code 1 phasor, 2 EMT; any other code gives all
/// of [`connections`]): phasor sends `V_ref`, `theta`, `omega` and returns `I`, `P_k`, `Q_k`;
/// EMT sends `v_ref` and `omega` (the meters' tuning) and returns `v_k`, `i`. The others
/// are read by neither side in that fidelity; a master that transfers only these moves 12
/// (EMT) or 18 (phasor) values per step for 3 DGs instead of 27.
pub fn connections_for(
    controllers: &[String],
    network: &str,
    fidelity: i32,
) -> Vec<(String, String)> {
    match fidelity {
        1 => wiring(
            controllers,
            network,
            &["V_ref", "theta", "omega"],
            &BACK_ALL[..3],
        ),
        2 => wiring(controllers, network, &["omega", "v_ref"], &BACK_ALL[3..]),
        _ => connections(controllers, network),
    }
}

/// Network outputs and the controller inputs they feed (`{k}`: the DG's position): the
/// phasor ones first, then the EMT ones.
const BACK_ALL: [(&str, &str); 5] = [
    ("I", "I"),
    ("P_{k}", "P"),
    ("Q_{k}", "Q"),
    ("v_{k}", "v"),
    ("i", "i"),
];

fn wiring(
    controllers: &[String],
    network: &str,
    forward: &[&str],
    back: &[(&str, &str)],
) -> Vec<(String, String)> {
    let mut c = Vec::with_capacity((forward.len() + back.len()) * controllers.len());
    for (i, dg) in controllers.iter().enumerate() {
        let k = (i + 1).to_string();
        for a in forward {
            c.push((format!("{dg}.{a}"), format!("{network}.{a}_{k}")));
        }
        for (a, b) in back {
            c.push((
                format!("{network}.{}", a.replace("{k}", &k)),
                format!("{dg}.{b}"),
            ));
        }
    }
    c
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fidelity_uses_a_part_of_the_wiring_and_together_all_of_it() {
        let dgs: Vec<String> = (1..=3).map(|k| format!("DG{k}")).collect();
        let all = connections(&dgs, "net");
        assert_eq!(all.len(), 27);
        assert!(all.contains(&("net.P_2".into(), "DG2.P".into())));
        assert!(all.contains(&("DG3.v_ref".into(), "net.v_ref_3".into())));
        let phasor = connections_for(&dgs, "net", 1);
        let emt = connections_for(&dgs, "net", 2);
        assert_eq!((phasor.len(), emt.len()), (18, 12));
        assert!(emt.contains(&("DG1.omega".into(), "net.omega_1".into())));
        assert!(emt.contains(&("net.v_1".into(), "DG1.v".into())));
        assert!(!emt
            .iter()
            .any(|(_, to)| to.ends_with(".P") || to.contains("theta")));
        assert!(!phasor
            .iter()
            .any(|(f, to)| f.contains("v_ref") || to.ends_with(".v")));
        for c in phasor.iter().chain(&emt) {
            assert!(all.contains(c), "{c:?}");
        }
        for c in &all {
            assert!(
                phasor.contains(c) || emt.contains(c),
                "{c:?} is used by no fidelity"
            );
        }
        assert_eq!(connections_for(&dgs, "net", 0), all);
    }
}
