//! The crate's one integration-test binary (each test binary links Bevy, so there is one).
//!
//! `cargo test` runs everything that needs only the shipped fixtures; the corpus suite
//! (`#[ignore = "needs ../shared/corpus"]`) runs with `cargo test -- --ignored`.

mod app;
mod architecture;
mod corpus;
mod film;
mod gis;
mod gis_city;
mod gis_crs;
mod lod;
mod plugins;
mod rig;
mod roam;
mod scene;
mod texturing;
mod tiles;
mod tiles_stream;
mod walk;
