//! The model's part of a serialized FMU state: every parameter and input as the variable
//! table lays them out (Integers, a block of Reals, Strings, per section, in value-reference
//! order), then the law's step, state and front end, and the unit's: the double loop's state,
//! the phasor compensation's lead and the last command.

use crate::DgControllerFmu;
use controller::{Command, DgState, FrontEndState, InnerState};
use fmi_export::state_io::{Reader, Writer};

pub(crate) fn write(m: &DgControllerFmu, out: &mut Vec<u8>) {
    let mut w = Writer::new(out);
    m.table_write_state(&mut w);
    w.bool(m.law.is_some());
    w.f64(m.law.map_or(0.0, |l| l.dt_s()));
    let s = &m.state;
    w.f64s(&[
        s.theta_turns,
        s.theta_lo_turns,
        s.p_f_w,
        s.q_f_w,
        s.i_a,
        s.phi,
        s.psi_f_rad,
        s.psi_err_rad,
    ]);
    w.u32(s.flags);
    w.bool(s.psi_valid);
    let f = &m.front;
    w.f64s(&[f.v_alpha, f.v_beta, f.i_alpha, f.i_beta]);
    w.u32(m.reported_flags);
    let (st, c) = (&m.inner_st, &m.cmd);
    w.f64s(&[
        st.x1,
        st.x2,
        st.u_next_v,
        m.lead_rad,
        c.v_rms_v,
        c.theta_rad,
        c.v_v,
    ]);
    w.bool(st.saturated);
}

/// Restores what [`write`] wrote into `m` (a clone the layer discards on `Err`).
pub(crate) fn read(m: &mut DgControllerFmu, bytes: &[u8]) -> Result<(), String> {
    let mut r = Reader::new(bytes);
    let old_table_file = m.settings.table_file.clone();
    m.table_read_state(&mut r)?;
    let has_law = r.bool()?;
    let dt = r.f64()?;
    let s = r.f64s()?;
    let flags = r.u32()?;
    let psi_valid = r.bool()?;
    let fe = r.f64s()?;
    let reported = r.u32()?;
    let unit = r.f64s()?;
    let saturated = r.bool()?;
    r.finish()?;
    if s.len() != 8 || fe.len() != 4 || unit.len() != 7 {
        return Err("state block has the wrong length".into());
    }
    if !s.iter().chain(&fe).chain(&unit).all(|x| x.is_finite()) {
        return Err("state holds non-finite values".into());
    }
    if m.settings.table_file != old_table_file {
        if let Err(e) = m.load_override_table() {
            return Err(format!("restoring table_file: {e}"));
        }
    }
    m.state = DgState {
        theta_turns: s[0],
        theta_lo_turns: s[1],
        p_f_w: s[2],
        q_f_w: s[3],
        i_a: s[4],
        phi: s[5],
        flags,
        psi_f_rad: s[6],
        psi_err_rad: s[7],
        psi_valid,
        omega_rad_s: 0.0,
    };
    // Derived (the carried tuning of `DgUnit::step_emt`), not in the format: from the state.
    if let Some(law) = &m.law {
        law.retune(&mut m.state);
    }
    m.front = FrontEndState {
        v_alpha: fe[0],
        v_beta: fe[1],
        i_alpha: fe[2],
        i_beta: fe[3],
    };
    m.reported_flags = reported;
    m.inner_st = InnerState {
        x1: unit[0],
        x2: unit[1],
        u_next_v: unit[2],
        saturated,
    };
    m.lead_rad = unit[3];
    m.cmd = Command {
        v_rms_v: unit[4],
        theta_rad: unit[5],
        v_v: unit[6],
    };
    if has_law {
        m.build_law(dt, false)?;
    } else {
        m.law = None;
    }
    Ok(())
}
