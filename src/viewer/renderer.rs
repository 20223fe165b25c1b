//! The wgpu renderer shared by the window and headless rendering.
//!
//! One frame is one render pass into a multisampled colour target with depth,
//! resolved into the caller's view:
//!
//! ```text
//!  ground grid (opaque) → capsules, instanced (opaque) → decals (blended:
//!  contact shadows, root trail)
//! ```
//!
//! [`Renderer::prepare`] turns a [`Scene`] into instance and vertex data and
//! uploads it; [`Renderer::encode`] records the pass. Buffers grow as needed
//! and are reused from frame to frame. Characters whose bones would be only
//! a few pixels thick are drawn with a coarser capsule (two draw calls in
//! all, however many characters).

use super::mesh::{self, CapsuleInstance, CapsuleVertex, DecalVertex};
use super::scene::Scene;
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// The depth buffer format.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The background colour (linear RGB), also the fog colour.
const SKY: [f32; 3] = [0.56, 0.63, 0.71];
/// Half the side of the drawn ground square, in metres.
const GROUND_HALF_SIZE: f32 = 60.0;
/// Distance at which the fog hides everything, in metres.
const FOG_DISTANCE: f32 = 55.0;

/// Per-frame constants, laid out as the shader's `Globals`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    grid: [f32; 4],
    ground_centre: [f32; 4],
    sky: [f32; 4],
}

/// A GPU buffer that grows to fit what is written to it.
struct GrowingBuffer {
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowingBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: 4096,
            usage,
            mapped_at_creation: false,
        });
        GrowingBuffer {
            buffer,
            usage,
            label,
        }
    }

    /// Uploads `bytes`, reallocating (to the next power of two) if they do not fit.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let needed = bytes.len() as u64;
        if needed > self.buffer.size() {
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: needed.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            });
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// Bones thinner than this many pixels are drawn with the coarse capsule.
const COARSE_BELOW_PX: f32 = 4.0;

/// A unit capsule mesh on the GPU, at one level of detail.
struct CapsuleMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl CapsuleMesh {
    fn new(device: &wgpu::Device, segments: u32, rings: u32) -> CapsuleMesh {
        let (vertices, indices) = mesh::unit_capsule(segments, rings);
        CapsuleMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("capsule vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("capsule indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: indices.len() as u32,
        }
    }

    /// Draws `instances` of this mesh (the instance buffer is bound at slot 1).
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, instances: std::ops::Range<u32>) {
        if instances.is_empty() {
            return;
        }
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint16);
        pass.draw_indexed(0..self.index_count, 0, instances);
    }
}

/// The multisampled colour and depth textures for one target size.
struct FrameTextures {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// Draws [`Scene`]s with wgpu.
pub struct Renderer {
    color_format: wgpu::TextureFormat,
    sample_count: u32,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    ground: wgpu::RenderPipeline,
    capsule: wgpu::RenderPipeline,
    decal: wgpu::RenderPipeline,
    fine: CapsuleMesh,
    coarse: CapsuleMesh,
    instances: GrowingBuffer,
    decals: GrowingBuffer,
    /// This frame's capsules: the first `fine_count` drawn with the fine mesh.
    instance_data: Vec<CapsuleInstance>,
    coarse_data: Vec<CapsuleInstance>,
    fine_count: u32,
    decal_data: Vec<DecalVertex>,
    frame: Option<FrameTextures>,
}

impl Renderer {
    /// Builds the pipelines for targets of `color_format`, drawn with
    /// `sample_count` samples per pixel (1 or 4).
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Renderer {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("clipgraph viewer"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders.wgsl").into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("viewer"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let builder = PipelineBuilder {
            device,
            shader: &shader,
            layout: &pipeline_layout,
            color_format,
            sample_count,
        };
        let ground = builder.build("ground", "vs_ground", "fs_ground", &[], false);
        let capsule_layouts = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<CapsuleVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<CapsuleInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![
                    2 => Float32x3, 3 => Float32, 4 => Float32x3, 5 => Float32, 6 => Float32x4
                ],
            }),
        ];
        let capsule = builder.build(
            "capsule",
            "vs_capsule",
            "fs_capsule",
            &capsule_layouts,
            false,
        );
        let decal_layout = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<DecalVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2, 2 => Float32x4],
        })];
        let decal = builder.build("decal", "vs_decal", "fs_decal", &decal_layout, true);
        let fine = CapsuleMesh::new(device, 14, 4);
        let coarse = CapsuleMesh::new(device, 7, 2);
        Renderer {
            color_format,
            sample_count,
            globals,
            bind_group,
            ground,
            capsule,
            decal,
            fine,
            coarse,
            instances: GrowingBuffer::new(device, "capsule instances", wgpu::BufferUsages::VERTEX),
            decals: GrowingBuffer::new(device, "decals", wgpu::BufferUsages::VERTEX),
            instance_data: Vec::new(),
            coarse_data: Vec::new(),
            fine_count: 0,
            decal_data: Vec::new(),
            frame: None,
        }
    }

    /// Converts the scene to GPU data and uploads it for a target of
    /// `width` × `height` pixels.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        (width, height): (u32, u32),
    ) {
        self.ensure_frame_textures(device, (width, height));
        let camera = &scene.camera;
        let light = Vec3::new(0.45, 0.85, 0.30).normalize();
        let globals = Globals {
            view_proj: camera
                .view_projection(width as f32 / height.max(1) as f32)
                .to_cols_array_2d(),
            eye: camera.eye().extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            grid: [
                scene.origin.x.rem_euclid(10.0) as f32,
                scene.origin.z.rem_euclid(10.0) as f32,
                GROUND_HALF_SIZE,
                FOG_DISTANCE,
            ],
            ground_centre: [camera.target.x, 0.0, camera.target.z, 0.0],
            sky: [SKY[0], SKY[1], SKY[2], 1.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.instance_data.clear();
        self.coarse_data.clear();
        self.decal_data.clear();
        // Pixels per metre at unit distance: h / (2·tan(fov/2)).
        let focal = height as f32 / (2.0 * (camera.fov_y * 0.5).tan());
        let eye = camera.eye();
        for character in &scene.characters {
            let distance = character
                .points
                .first()
                .map_or(1.0, |p| p.distance(eye).max(0.1));
            let radius_px = character.bone_radius * focal / distance;
            let out = if radius_px >= COARSE_BELOW_PX {
                &mut self.instance_data
            } else {
                &mut self.coarse_data
            };
            mesh::push_capsules(character, out);
            mesh::push_shadow(character, &mut self.decal_data);
            mesh::push_trail(character, &mut self.decal_data);
        }
        self.fine_count = self.instance_data.len() as u32;
        self.instance_data.extend_from_slice(&self.coarse_data);
        self.instances
            .write(device, queue, bytemuck::cast_slice(&self.instance_data));
        self.decals
            .write(device, queue, bytemuck::cast_slice(&self.decal_data));
    }

    /// Records the frame's render pass into `encoder`, drawing into `target`
    /// (which must be the size given to the last [`Renderer::prepare`]).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        let Some(frame) = &self.frame else { return };
        let (view, resolve_target) = match &frame.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let [r, g, b] = SKY;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f64::from(r),
                        g: f64::from(g),
                        b: f64::from(b),
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &frame.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&self.ground);
        pass.draw(0..6, 0..1);
        if !self.instance_data.is_empty() {
            pass.set_pipeline(&self.capsule);
            pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
            let total = self.instance_data.len() as u32;
            self.fine.draw(&mut pass, 0..self.fine_count);
            self.coarse.draw(&mut pass, self.fine_count..total);
        }
        if !self.decal_data.is_empty() {
            pass.set_pipeline(&self.decal);
            pass.set_vertex_buffer(0, self.decals.buffer.slice(..));
            pass.draw(0..self.decal_data.len() as u32, 0..1);
        }
    }

    /// (Re)creates the MSAA and depth textures when the target size changes.
    fn ensure_frame_textures(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.frame.as_ref().is_some_and(|f| f.size == size) {
            return;
        }
        let texture = |label, format, sample_count| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0.max(1),
                        height: size.1.max(1),
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let msaa = (self.sample_count > 1)
            .then(|| texture("msaa colour", self.color_format, self.sample_count));
        let depth = texture("depth", DEPTH_FORMAT, self.sample_count);
        self.frame = Some(FrameTextures { size, msaa, depth });
    }
}

/// What every pipeline of the renderer shares.
struct PipelineBuilder<'a> {
    device: &'a wgpu::Device,
    shader: &'a wgpu::ShaderModule,
    layout: &'a wgpu::PipelineLayout,
    color_format: wgpu::TextureFormat,
    sample_count: u32,
}

impl PipelineBuilder<'_> {
    /// A triangle-list pipeline; `blended` ones test depth without writing it.
    fn build(
        &self,
        label: &str,
        vertex: &str,
        fragment: &str,
        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
        blended: bool,
    ) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(self.layout),
                vertex: wgpu::VertexState {
                    module: self.shader,
                    entry_point: Some(vertex),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!blended),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: self.sample_count,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: self.shader,
                    entry_point: Some(fragment),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.color_format,
                        blend: blended.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}
