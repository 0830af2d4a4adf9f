//! Machining process stability: what depth of cut a structure's tool-point receptance allows
//! before regenerative chatter sets in.
//!
//! - [`lobes`]: milling stability lobes by the zero-order (average tooth angle) method of
//!   Altintas and Budak (1995): the directional coefficients, the absolute limit, the lobes
//!   and their envelope on a spindle-speed grid.
//! - [`cut`]: the cut as the user gives it (mm, deg, N/mm²), checked against physical ranges.
//! - [`stability`]: the lobes at a pose of the machine, from the FE model's tool-point FRF in
//!   the plane normal to the tool axis, scanned over the band the mesh resolves.
//! - [`stability_map`]: the absolute limit at every pose of the work plane.
//! - [`report`]: `covalid lobes` as a library: the request checked, one pose's report, the
//!   figure and the tables.

pub mod cut;
pub mod lobes;
pub mod report;
pub mod stability;
pub mod stability_map;
