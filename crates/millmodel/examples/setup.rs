//! Prints the set-up of the default mill (Table 1 of seeds 002/003).
fn main() -> Result<(), millmodel::MillError> {
    let p = millmodel::MillParams::default();
    let op = millmodel::OperatingPoint::new(&p)?;
    println!("stand  P[kN]   R'[mm]  kbar[MPa]  Q[kN/mm]  dh/dS   f       S[mm]   V_R[mm/s]  V_out  delay[s]");
    for (i, s) in op.stands.iter().enumerate() {
        println!(
            "{:>5} {:8.1} {:7.1} {:9.1} {:9.1} {:6.3} {:7.4} {:7.4} {:9.1} {:8.1} {:6.3}",
            i + 1,
            s.bite.force,
            s.bite.deformed_radius,
            s.bite.mean_resistance,
            s.plastic_modulus,
            s.gauge_gain,
            s.bite.forward_slip,
            s.gap,
            s.roll_speed,
            s.exit_speed,
            s.transport_delay
        );
    }
    println!(
        "mass flow {} mm²/s, residual {:e}",
        op.mass_flow, op.mass_flow_residual
    );
    Ok(())
}
