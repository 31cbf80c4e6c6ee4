//! Print the default platform's analysis at its home pose.
use stewart_vib::{FrameChoice, Platform};

fn main() -> Result<(), stewart_vib::Error> {
    let platform = Platform::default();
    let a = platform.analyze(platform.home(), FrameChoice::Com)?;
    println!("leg lengths (m): {:?}", a.legs.lengths);
    println!("frequencies (Hz): {:?}", a.modes.frequencies_hz());
    println!("damping ratios: {:?}", a.damped.damping_ratios);
    println!(
        "margin: {:?}, min_eig: {:?}, over-damped: {}",
        a.overdamping.margin, a.overdamping.min_eig, a.overdamping.overdamped
    );
    Ok(())
}
