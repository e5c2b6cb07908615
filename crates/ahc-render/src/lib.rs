//! Headless offscreen rendering and video encoding.
