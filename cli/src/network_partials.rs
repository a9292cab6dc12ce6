//! The network FMU's directional derivatives as the stability analysis' network partials
//! (`cascade-fmu stability --model full --jacobian fmu`, `docs/design.md` §5.3): at each
//! operating point a phasor-fidelity instance of `CascadedNetwork.fmu`, through our importer,
//! with the analysis' circuit values and the point's inputs, gives `I`, `P_k`, `Q_k` and their
//! partials along `V_ref_k`, `theta_k` and every `omega_k` together.

use cascaded_network::{vr, NetworkDefaults};
use design::Config;
use importer::{FmiVersion, Fmu, Instance};
use network::{Circuit, Load};
use stability::full::{NetworkPartials, NetworkTangent};
use stability::Error;
use std::path::Path;

/// An opened `CascadedNetwork.fmu` that provides directional derivatives and belongs to the
/// configuration analysed.
pub struct FmuNetwork {
    fmu: Fmu,
    label: String,
    n: usize,
    /// The table's (FMI 2.0) value references to the opened FMU's, by name: in FMI 3.0 the
    /// per-DG `X_k` is element k of the array `X`, which our importer's view offers under
    /// that name and gathers into whole arrays (`docs/design.md` §6.11).
    vrs: std::collections::HashMap<u32, u32>,
}

impl FmuNetwork {
    /// Opens `path` and checks that it can serve: a Co-Simulation FMU that declares
    /// directional derivatives, built from `cfg` (its GUID, or FMI 3.0 `instantiationToken`, is
    /// the one `cfg` gives). Each refusal says what to do.
    pub fn open(path: &Path, cfg: &Config) -> Result<FmuNetwork, String> {
        if !path.is_file() {
            return Err(format!(
                "{}: no such file (cascade-fmu build --config FILE --out DIR writes \
                 DIR/CascadedNetwork.fmu, and DIR/fmi3/CascadedNetwork.fmu)",
                path.display()
            ));
        }
        let fmu = Fmu::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let version = match fmu.fmi_version() {
            FmiVersion::V3 => "FMI 3.0",
            _ => "FMI 2.0",
        };
        let label = format!("{} ({version})", path.display());
        let Some(cs) = fmu.model_description().co_simulation.as_ref() else {
            return Err(format!("{label}: no Co-Simulation interface"));
        };
        if !cs.provides_directional_derivative {
            return Err(format!(
                "{label} declares no directional derivatives (providesDirectionalDerivative is \
                 false): --jacobian fmu needs a CascadedNetwork.fmu that provides them (rebuild \
                 it with cascade-fmu build), or use --jacobian numerical"
            ));
        }
        let d = NetworkDefaults::from_config(cfg)?;
        let want = match fmu.fmi_version() {
            FmiVersion::V3 => cascaded_network::model_description_fmi3(&d)?.instantiation_token,
            _ => cascaded_network::model_description(&d)?.guid,
        };
        if fmu.guid() != want {
            return Err(format!(
                "{label} was not built from this configuration (its GUID {}, the configuration \
                 gives {want}): rebuild it with cascade-fmu build --config",
                fmu.guid()
            ));
        }
        let vrs = cascaded_network::variables(&d)
            .iter()
            .map(|v| Ok((v.vr, fmu.vr(v.name)?.value_reference)))
            .collect::<Result<_, importer::ImportError>>()
            .map_err(|e| format!("{label}: {e}"))?;
        Ok(FmuNetwork {
            fmu,
            label,
            n: d.n(),
            vrs,
        })
    }

    /// The opened FMU's value references of the table's `vrs`.
    fn at(&self, vrs: &[u32]) -> Vec<u32> {
        vrs.iter().map(|v| self.vrs[v]).collect()
    }

    fn err(&self, e: impl std::fmt::Display) -> Error {
        Error::Network(format!("{}: {e}", self.label))
    }

    /// A phasor instance with `circuit`'s values and the inputs set, initialised.
    fn instance(
        &self,
        circuit: &Circuit,
        v_rms: &[f64],
        theta_rad: &[f64],
        omega_rad_s: f64,
        load: &Load,
    ) -> Result<Instance, Error> {
        let inst = self
            .fmu
            .instantiate("stability", false, false)
            .map_err(|e| self.err(e))?;
        inst.set_integer(&self.at(&[vr::FIDELITY]), &[1])
            .map_err(|e| self.err(e))?;
        for (i, b) in circuit.branches.iter().enumerate() {
            let k = i + 1;
            inst.set_real(
                &self.at(&[
                    vr::dg(k, vr::L_LINE),
                    vr::dg(k, vr::R_LINE),
                    vr::dg(k, vr::L_F),
                    vr::dg(k, vr::R_F),
                    vr::dg(k, vr::C_F),
                    vr::dg(k, vr::R_D),
                ]),
                &[
                    b.l_line_h,
                    b.r_line_ohm,
                    b.l_f_h,
                    b.r_f_ohm,
                    b.c_f_f,
                    b.r_d_ohm,
                ],
            )
            .map_err(|e| self.err(e))?;
        }
        inst.setup_experiment(None, 0.0, None)
            .map_err(|e| self.err(e))?;
        inst.enter_initialization_mode().map_err(|e| self.err(e))?;
        for k in 1..=self.n {
            inst.set_real(
                &self.at(&[
                    vr::dg(k, vr::V_REF),
                    vr::dg(k, vr::THETA),
                    vr::dg(k, vr::OMEGA),
                ]),
                &[v_rms[k - 1], theta_rad[k - 1], omega_rad_s],
            )
            .map_err(|e| self.err(e))?;
        }
        inst.set_real(&self.at(&[vr::R_LOAD, vr::L_LOAD]), &[load.r_ohm, load.l_h])
            .map_err(|e| self.err(e))?;
        inst.exit_initialization_mode().map_err(|e| self.err(e))?;
        Ok(inst)
    }
}

impl NetworkPartials for FmuNetwork {
    fn source(&self) -> String {
        self.label.clone()
    }

    fn partials(
        &mut self,
        circuit: &Circuit,
        v_rms: &[f64],
        theta_rad: &[f64],
        omega_rad_s: f64,
        load: &Load,
    ) -> Result<NetworkTangent, Error> {
        let n = self.n;
        if circuit.n() != n || v_rms.len() != n || theta_rad.len() != n {
            return Err(self.err(format!("the FMU has {n} DGs, the analysis {}", circuit.n())));
        }
        let inst = self.instance(circuit, v_rms, theta_rad, omega_rad_s, load)?;
        let mut unknowns = vec![vr::I];
        unknowns.extend((1..=n).map(|k| vr::dg(k, vr::P)));
        unknowns.extend((1..=n).map(|k| vr::dg(k, vr::Q)));
        let unknowns = self.at(&unknowns);
        let y = inst.get_real(&unknowns).map_err(|e| self.err(e))?;
        let m = 2 * n + 1;
        let mut jacobian = nalgebra::DMatrix::zeros(m, m);
        let omegas: Vec<u32> = (1..=n).map(|k| vr::dg(k, vr::OMEGA)).collect();
        for c in 0..m {
            // V_k, theta_k alone; ω: every omega_k together (the analysis' network frequency).
            let (knowns, seed) = if c < n {
                (vec![vr::dg(c + 1, vr::V_REF)], vec![1.0])
            } else if c < 2 * n {
                (vec![vr::dg(c - n + 1, vr::THETA)], vec![1.0])
            } else {
                (omegas.clone(), vec![1.0; n])
            };
            let col = inst
                .get_directional_derivative(&unknowns, &self.at(&knowns), &seed)
                .map_err(|e| self.err(e))?;
            for (r, x) in col.iter().enumerate() {
                jacobian[(r, c)] = *x;
            }
        }
        inst.terminate().map_err(|e| self.err(e))?;
        Ok(NetworkTangent {
            i_rms_a: y[0],
            p_w: y[1..=n].to_vec(),
            q_var: y[n + 1..].to_vec(),
            jacobian,
        })
    }
}
