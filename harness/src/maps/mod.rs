//! Work-plane maps and design sweeps (the paper's Figs. 8 to 11): the model's map turned into
//! extremes and files ([`workplane`]), reach marks ([`reach`]), design sweeps ([`sweep`]), Eq. 15's
//! sensitivities by the scenario's fields ([`sensitivity`]), a
//! figure's plain data ([`figures`]) and its PNG ([`plot`]), the maps' tables for people
//! ([`text`]).

pub mod compliance;
pub mod figures;
pub mod plot;
pub mod reach;
pub mod sensitivity;
pub mod sweep;
pub mod text;
pub mod workplane;
