//! WGSL → SPIR-V with every float instruction decorated `NoContraction`, and
//! loading it through wgpu's SPIR-V passthrough.
//!
//! Why (docs/gpu.md, measured on lavapipe): Mesa's compiler rewrites
//! float expressions (`a*b + b*c → b*(a + c)`, `(b + c) − b → c`, constant
//! chains folded) unless each instruction carries `NoContraction`, and naga
//! emits none. With the decoration on every float arithmetic instruction, the
//! extended instructions and the float comparisons, no rewrite was seen and
//! the kernels match Rust bit for bit. wgpu's normal path would re-translate
//! the module and drop the decorations, so the words are handed to the
//! driver as they are (`Features::PASSTHROUGH_SHADERS`).

use std::borrow::Cow;

/// SPIR-V opcodes whose result gets `NoContraction`: OpFNegate, OpFAdd,
/// OpFSub, OpFMul, OpFDiv, OpFRem, OpFMod, the vector/matrix products
/// (OpVectorTimesScalar … OpOuterProduct, OpDot), OpExtInst and the float
/// comparisons OpFOrdEqual … OpFUnordGreaterThanEqual.
const DECORATED_OPS: &[u16] = &[
    127, 129, 131, 133, 136, 140, 141, 142, 143, 144, 145, 146, 148, 12, 180, 181, 182, 183, 184,
    185, 186, 187, 188, 189, 190, 191,
];
/// OpDecorate.
const OP_DECORATE: u16 = 71;
/// The decoration `NoContraction`.
const DECORATION_NO_CONTRACTION: u32 = 42;
/// Opcodes of the annotation section (OpDecorate, OpMemberDecorate,
/// OpDecorationGroup, OpGroupDecorate, OpGroupMemberDecorate, OpDecorateId,
/// OpDecorateString, OpMemberDecorateString): the new decorations go before
/// the first of them.
const ANNOTATION_OPS: &[u16] = &[71, 72, 73, 74, 75, 332, 5632, 5633];

/// Why a kernel could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// naga rejected the WGSL.
    #[error("WGSL `{label}`: {message}")]
    Wgsl {
        /// The module's label.
        label: String,
        /// naga's message, with the source location.
        message: String,
    },
    /// The SPIR-V words are not a module this pass understands.
    #[error("SPIR-V `{label}`: {message}")]
    Spirv {
        /// The module's label.
        label: String,
        /// What is wrong.
        message: String,
    },
    /// The adapter lacks what the module needs.
    #[error("`{label}` cannot run on {adapter}: {message}")]
    Adapter {
        /// The module's label.
        label: String,
        /// The adapter's name.
        adapter: String,
        /// What it lacks.
        message: String,
    },
}

/// Parses and validates `source` with naga and writes SPIR-V 1.3 for the
/// compute entry point `entry` (bounds checks: restrict; no loop bounding,
/// every loop of the kernels is bounded; workgroup memory not zeroed, the
/// kernels initialise what they read).
pub fn wgsl_to_spirv(label: &str, source: &str, entry: &str) -> Result<Vec<u32>, ShaderError> {
    let wgsl_err = |message: String| ShaderError::Wgsl {
        label: label.to_string(),
        message,
    };
    let module =
        naga::front::wgsl::parse_str(source).map_err(|e| wgsl_err(e.emit_to_string(source)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default() | naga::valid::Capabilities::SUBGROUP,
    )
    .subgroup_stages(naga::valid::ShaderStages::COMPUTE)
    .subgroup_operations(naga::valid::SubgroupOperationSet::all())
    .validate(&module)
    .map_err(|e| wgsl_err(e.emit_to_string(source)))?;
    let restrict = naga::proc::BoundsCheckPolicy::Restrict;
    let options = naga::back::spv::Options {
        lang_version: (1, 3),
        bounds_check_policies: naga::proc::BoundsCheckPolicies {
            index: restrict,
            buffer: restrict,
            image_load: restrict,
            binding_array: restrict,
        },
        zero_initialize_workgroup_memory: naga::back::spv::ZeroInitializeWorkgroupMemoryMode::None,
        force_loop_bounding: false,
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: naga::ShaderStage::Compute,
        entry_point: entry.to_string(),
    };
    let words =
        naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline)).map_err(|e| {
            ShaderError::Spirv {
                label: label.to_string(),
                message: e.to_string(),
            }
        })?;
    decorate_no_contraction(&words).map_err(|message| ShaderError::Spirv {
        label: label.to_string(),
        message,
    })
}

/// Returns `words` with `OpDecorate <id> NoContraction` added for the result
/// of every instruction in `DECORATED_OPS` (the float arithmetic), inserted before the module's
/// first annotation.
pub fn decorate_no_contraction(words: &[u32]) -> Result<Vec<u32>, String> {
    const HEADER: usize = 5;
    if words.len() < HEADER || words[0] != 0x0723_0203 {
        return Err("not a SPIR-V module (bad magic number)".into());
    }
    let mut ids = Vec::new();
    let mut first_annotation = None;
    let mut at = HEADER;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let op = (words[at] & 0xffff) as u16;
        if count == 0 || at + count > words.len() {
            return Err(format!("malformed instruction at word {at}"));
        }
        if first_annotation.is_none() && ANNOTATION_OPS.contains(&op) {
            first_annotation = Some(at);
        }
        if DECORATED_OPS.contains(&op) {
            // [opcode, result type, result id, operands…]
            if count < 3 {
                return Err(format!("opcode {op} without a result at word {at}"));
            }
            ids.push(words[at + 2]);
        }
        at += count;
    }
    let insert_at = first_annotation.ok_or("module has no annotation section")?;
    let mut out = Vec::with_capacity(words.len() + 3 * ids.len());
    out.extend_from_slice(&words[..insert_at]);
    for id in ids {
        out.extend_from_slice(&[
            (3 << 16) | OP_DECORATE as u32,
            id,
            DECORATION_NO_CONTRACTION,
        ]);
    }
    out.extend_from_slice(&words[insert_at..]);
    Ok(out)
}

/// How a module reached the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loading {
    /// naga SPIR-V with NoContraction, through passthrough.
    Passthrough,
    /// wgpu's ordinary WGSL path (the driver may rewrite float expressions).
    Wgsl,
}

/// Builds the compute module `source` for `device`: through passthrough with
/// NoContraction when `loading` says so, else through wgpu's WGSL path.
pub fn create_module(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    entry: &str,
    workgroup_size: (u32, u32, u32),
    loading: Loading,
) -> Result<wgpu::ShaderModule, ShaderError> {
    match loading {
        Loading::Wgsl => {
            // Validate with naga first for a readable error.
            wgsl_to_spirv(label, source, entry)?;
            Ok(device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(source)),
            }))
        }
        Loading::Passthrough => {
            let words = wgsl_to_spirv(label, source, entry)?;
            let desc = wgpu::ShaderModuleDescriptorPassthrough {
                label: Some(label),
                entry_points: Cow::Owned(vec![wgpu::PassthroughShaderEntryPoint {
                    name: Cow::Borrowed(entry),
                    workgroup_size,
                }]),
                spirv: Some(Cow::Owned(words)),
                ..Default::default()
            };
            // SAFETY: `create_shader_module_passthrough` skips wgpu's own
            // validation and hands the words to the driver. They are naga's
            // output for a module naga has just validated, changed only by
            // adding `OpDecorate <id> NoContraction` for existing result ids
            // in the annotation section, which keeps the module valid
            // SPIR-V; the device was created with PASSTHROUGH_SHADERS
            // (the caller picks `Loading::Passthrough` only then), and the
            // pipeline that uses it is built with an explicit layout that
            // matches the module's bindings (kernel.rs, probe.rs).
            #[allow(unsafe_code)]
            let module = unsafe { device.create_shader_module_passthrough(desc) };
            Ok(module)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decorates_every_float_add_before_the_first_annotation() {
        let source = "@group(0) @binding(0) var<storage, read_write> b: array<f32>;\n\
                      @compute @workgroup_size(1) fn main() { b[0] = (b[1] + b[2]) * b[3]; }";
        let words = wgsl_to_spirv("test", source, "main").unwrap();
        let mut at = 5;
        let mut decorated = Vec::new();
        let mut results = Vec::new();
        while at < words.len() {
            let count = (words[at] >> 16) as usize;
            let op = words[at] & 0xffff;
            if op == 71 && words[at + 2] == 42 {
                decorated.push(words[at + 1]);
            }
            if op == 129 || op == 133 {
                results.push(words[at + 2]);
            }
            at += count;
        }
        assert_eq!(results.len(), 2);
        for id in results {
            assert!(decorated.contains(&id), "result {id} not decorated");
        }
    }
}
