use covalid_model::{A3Params, structured::*, workplane::*};
fn main() {
    let p = A3Params::prototype();
    let grid = Grid {
        z_m: 0.775,
        theta_max_rad: 40f64.to_radians(),
        points_per_side: 41,
    };
    let pts = grid.points().unwrap();
    let n: usize = std::env::var("NPTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(pts.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let f = pool
        .install(|| frequencies(&p, &pts[..n], 2, &KrylovParams::frequencies_only(), &|| {}))
        .unwrap();
    println!("{}", f[0][0]);
}
