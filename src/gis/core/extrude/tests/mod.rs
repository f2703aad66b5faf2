//! Tests of the extrusion: self-made footprints (a rectangle, a concave L, a square with a
//! square hole, a 100-gon, a block with two holes, a notched rectangle).

mod batch;
mod checks;
mod errors;
mod flat;
mod shapes;
mod sloped;
