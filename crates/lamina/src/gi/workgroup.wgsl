// The workgroup side of the GI passes that run one invocation per pixel (or cell), read by the
// Rust side through `Program::constant` to size its dispatches.
const WORKGROUP: u32 = 8u;
