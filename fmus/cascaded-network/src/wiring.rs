//! How the controllers and the network are wired: which controller output feeds which
//! network input and back, for each fidelity.
//!
//! The network takes each controller's command (`V_cmd`, `theta_cmd`, `v_cmd`: the law's
//! reference plus the line-drop compensation, or in fidelity 3 the double loop's bridge
//! voltage), not the law's reference (`V_ref`, `theta`, `v_ref`), which stays an output for
//! observers.

/// Controller outputs and the network inputs they feed (`{k}`: the DG's position).
const FORWARD: [(&str, &str); 4] = [
    ("V_cmd", "V_ref_{k}"),
    ("theta_cmd", "theta_{k}"),
    ("omega", "omega_{k}"),
    ("v_cmd", "v_ref_{k}"),
];

/// Network outputs and the controller inputs they feed: the phasor ones, the EMT ones, then
/// the double loop's (fidelity 3).
const BACK: [(&str, &str); 6] = [
    ("I", "I"),
    ("P_{k}", "P"),
    ("Q_{k}", "Q"),
    ("v_{k}", "v"),
    ("i", "i"),
    ("i_f_{k}", "i_f"),
];

/// How `n` DgController instances (`controllers`, in string order) connect to a network
/// instance: `(from, to)` pairs of `instance.variable`, for every fidelity (wired once, the
/// fidelity can then be switched by the `fidelity` parameters alone): 10 per DG.
pub fn connections(controllers: &[String], network: &str) -> Vec<(String, String)> {
    let codes = vec![0; controllers.len()];
    connections_for(controllers, network, &codes)
}

/// The connections that each controller's fidelity code uses (`fidelity[i]` for
/// `controllers[i]`: 1 phasor, 2 EMT, 3 EMT with the double loop; any other code gives all of
/// [`connections`] for that DG): phasor sends `V_cmd`, `theta_cmd`, `omega` and returns `I`,
/// `P_k`, `Q_k`; EMT sends `omega` (the meters' tuning) and `v_cmd` and returns `v_k`, `i`;
/// the double loop also returns `i_f_k`. The others are read by neither side in that
/// fidelity; a master that transfers only these moves 12 (EMT), 15 (EMT, double loops) or 18
/// (phasor) values per step for 3 DGs instead of 30.
pub fn connections_for(
    controllers: &[String],
    network: &str,
    fidelity: &[i32],
) -> Vec<(String, String)> {
    let mut c = Vec::with_capacity(10 * controllers.len());
    for (i, dg) in controllers.iter().enumerate() {
        let (forward, back): (&[_], &[_]) = match fidelity.get(i).copied().unwrap_or(0) {
            1 => (&FORWARD[..3], &BACK[..3]),
            2 => (&FORWARD[2..], &BACK[3..5]),
            3 => (&FORWARD[2..], &BACK[3..]),
            _ => (&FORWARD, &BACK),
        };
        let k = (i + 1).to_string();
        for (a, b) in forward {
            c.push((
                format!("{dg}.{a}"),
                format!("{network}.{}", b.replace("{k}", &k)),
            ));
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
        assert_eq!(all.len(), 30);
        assert!(all.contains(&("net.P_2".into(), "DG2.P".into())));
        assert!(all.contains(&("DG3.v_cmd".into(), "net.v_ref_3".into())));
        assert!(all.contains(&("DG1.V_cmd".into(), "net.V_ref_1".into())));
        assert!(all.contains(&("net.i_f_2".into(), "DG2.i_f".into())));
        // The law's reference is never the network's input.
        assert!(!all
            .iter()
            .any(|(f, _)| f.ends_with(".V_ref") || f.ends_with(".theta") || f.ends_with(".v_ref")));
        let phasor = connections_for(&dgs, "net", &[1; 3]);
        let emt = connections_for(&dgs, "net", &[2; 3]);
        let double = connections_for(&dgs, "net", &[3; 3]);
        assert_eq!((phasor.len(), emt.len(), double.len()), (18, 12, 15));
        assert!(emt.contains(&("DG1.omega".into(), "net.omega_1".into())));
        assert!(emt.contains(&("net.v_1".into(), "DG1.v".into())));
        assert!(!emt.iter().any(|(f, _)| f.contains("i_f")));
        assert!(double.contains(&("net.i_f_3".into(), "DG3.i_f".into())));
        assert!(!emt
            .iter()
            .any(|(_, to)| to.ends_with(".P") || to.contains("theta")));
        assert!(!phasor
            .iter()
            .any(|(f, to)| f.contains("v_cmd") || to.ends_with(".v")));
        // Mixed: one DG with a double loop in an EMT string.
        let mixed = connections_for(&dgs, "net", &[2, 3, 2]);
        assert_eq!(mixed.len(), 13);
        for c in phasor.iter().chain(&emt).chain(&double) {
            assert!(all.contains(c), "{c:?}");
        }
        for c in &all {
            assert!(
                phasor.contains(c) || double.contains(c),
                "{c:?} is used by no fidelity"
            );
        }
        assert_eq!(connections_for(&dgs, "net", &[0; 3]), all);
    }
}
