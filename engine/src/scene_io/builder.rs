//! A small helper that packs accessors into one binary buffer and assembles a glTF root.

use std::collections::BTreeMap;

use base64::Engine as _;
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

/// Packs vertex data into one buffer and collects meshes, materials and nodes.
pub struct GltfBuilder {
    root: json::Root,
    bin: Vec<u8>,
    buffer: json::Index<json::Buffer>,
}

impl Default for GltfBuilder {
    fn default() -> Self {
        GltfBuilder::new()
    }
}

impl GltfBuilder {
    /// An empty document with one (growing) buffer.
    pub fn new() -> GltfBuilder {
        let mut root = json::Root::default();
        root.asset.generator = Some("shadow_dm engine".into());
        let buffer = root.push(json::Buffer {
            byte_length: USize64(0),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: None,
        });
        GltfBuilder {
            root,
            bin: Vec::new(),
            buffer,
        }
    }

    fn view(
        &mut self,
        bytes: &[u8],
        target: json::buffer::Target,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: self.buffer,
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: None,
            extras: Default::default(),
            name: None,
            target: Some(Valid(target)),
        })
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        component: json::accessor::ComponentType,
        type_: json::accessor::Type,
        minmax: Option<(json::Value, json::Value)>,
        target: json::buffer::Target,
    ) -> json::Index<json::Accessor> {
        let view = self.view(bytes, target);
        let (min, max) = match minmax {
            Some((a, b)) => (Some(a), Some(b)),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A VEC3 float accessor; with `bounds`, min and max are recorded (required for POSITION).
    pub fn vec3(&mut self, data: &[[f32; 3]], bounds: bool) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let minmax = bounds.then(|| {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in data {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (
                json::Value::from(lo.to_vec()),
                json::Value::from(hi.to_vec()),
            )
        });
        self.accessor(
            &bytes,
            data.len(),
            json::accessor::ComponentType::F32,
            json::accessor::Type::Vec3,
            minmax,
            json::buffer::Target::ArrayBuffer,
        )
    }

    /// A SCALAR float accessor.
    pub fn scalars(&mut self, data: &[f32]) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = data.iter().flat_map(|c| c.to_le_bytes()).collect();
        self.accessor(
            &bytes,
            data.len(),
            json::accessor::ComponentType::F32,
            json::accessor::Type::Scalar,
            None,
            json::buffer::Target::ArrayBuffer,
        )
    }

    /// An index accessor (u16 when the values fit, else u32).
    pub fn indices(&mut self, data: &[u32]) -> json::Index<json::Accessor> {
        let max = data.iter().copied().max().unwrap_or(0);
        if max < u16::MAX as u32 {
            let bytes: Vec<u8> = data
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect();
            self.accessor(
                &bytes,
                data.len(),
                json::accessor::ComponentType::U16,
                json::accessor::Type::Scalar,
                None,
                json::buffer::Target::ElementArrayBuffer,
            )
        } else {
            let bytes: Vec<u8> = data.iter().flat_map(|i| i.to_le_bytes()).collect();
            self.accessor(
                &bytes,
                data.len(),
                json::accessor::ComponentType::U32,
                json::accessor::Type::Scalar,
                None,
                json::buffer::Target::ElementArrayBuffer,
            )
        }
    }

    /// A material; `emissive` is `(factor, strength)`.
    pub fn material(
        &mut self,
        name: &str,
        base_color: [f64; 3],
        emissive: Option<([f64; 3], f64)>,
    ) -> json::Index<json::Material> {
        let mut m = json::Material {
            name: Some(name.into()),
            ..Default::default()
        };
        m.pbr_metallic_roughness.base_color_factor = json::material::PbrBaseColorFactor([
            base_color[0] as f32,
            base_color[1] as f32,
            base_color[2] as f32,
            1.0,
        ]);
        m.pbr_metallic_roughness.metallic_factor = json::material::StrengthFactor(0.0);
        if let Some((factor, strength)) = emissive {
            m.emissive_factor = json::material::EmissiveFactor(factor.map(|c| c as f32));
            if strength != 1.0 {
                let ext = json::extensions::material::Material {
                    emissive_strength: Some(json::extensions::material::EmissiveStrength {
                        emissive_strength: json::extensions::material::EmissiveStrengthFactor(
                            strength as f32,
                        ),
                    }),
                };
                m.extensions = Some(ext);
                let name = "KHR_materials_emissive_strength".to_string();
                if !self.root.extensions_used.contains(&name) {
                    self.root.extensions_used.push(name);
                }
            }
        }
        self.root.push(m)
    }

    /// A triangle primitive.
    pub fn primitive(
        attributes: Vec<(json::mesh::Semantic, json::Index<json::Accessor>)>,
        indices: json::Index<json::Accessor>,
        material: json::Index<json::Material>,
    ) -> json::mesh::Primitive {
        let mut map = BTreeMap::new();
        for (s, a) in attributes {
            map.insert(Valid(s), a);
        }
        json::mesh::Primitive {
            attributes: map,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }
    }

    /// A mesh.
    pub fn mesh(
        &mut self,
        name: &str,
        primitives: Vec<json::mesh::Primitive>,
    ) -> json::Index<json::Mesh> {
        self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.into()),
            primitives,
            weights: None,
        })
    }

    /// A node.
    pub fn node(&mut self, node: json::Node) -> json::Index<json::Node> {
        self.root.push(node)
    }

    fn finish(mut self, nodes: Vec<json::Index<json::Node>>) -> (json::Root, Vec<u8>) {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.root.buffers[0].byte_length = USize64::from(self.bin.len());
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: None,
            nodes,
        });
        self.root.scene = Some(scene);
        (self.root, self.bin)
    }

    /// A self-contained `.gltf` (JSON, buffer as a base64 data URI).
    pub fn into_gltf_json(self, nodes: Vec<json::Index<json::Node>>) -> String {
        let (mut root, bin) = self.finish(nodes);
        root.buffers[0].uri = Some(format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        ));
        // Pretty JSON for small documents (readable in a diff), compact for large ones.
        let mut s = if root.nodes.len() <= 256 {
            json::serialize::to_string_pretty(&root)
        } else {
            json::serialize::to_string(&root)
        }
        .expect("glTF JSON serializes");
        s.push('\n');
        s
    }

    /// A binary `.glb`.
    pub fn into_glb(self, nodes: Vec<json::Index<json::Node>>) -> Vec<u8> {
        let (root, bin) = self.finish(nodes);
        let json_bytes = json::serialize::to_vec(&root).expect("glTF JSON serializes");
        glb_bytes(&json_bytes, &bin)
    }
}

/// Packs a JSON chunk and a binary chunk into a GLB container (both padded to 4 bytes).
pub fn glb_bytes(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| n.div_ceil(4) * 4;
    let (jlen, blen) = (pad(json.len()), pad(bin.len()));
    let total = 12 + 8 + jlen + 8 + blen;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(jlen as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(out.len() + jlen - json.len(), b' ');
    out.extend_from_slice(&(blen as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out.resize(out.len() + blen - bin.len(), 0);
    out
}
