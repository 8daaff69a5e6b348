//! The value cache of a receiver: exact values already computed (vertex values, refinement
//! probes), kept between its rebuilds and reused where nothing they depend on moved. What the
//! paper calls the lists of vertices whose visibility changed are exactly its misses.

use crate::cells::dm_tree::ReceiverDm;
use crate::model::FaceId;
use crate::reference::exact::{ExactReference, ReferenceScratch, SamplePoint};

/// Exact values already computed on one receiver, kept between its rebuilds: the irradiance at
/// a point of the receiver (its 2D position, bit for bit) with a given occluder list (in
/// order) depends on nothing else, so it stays right as long as no face of the list moves.
///
/// Each rebuild of the receiver is a pass ([`ValueCache::begin`] with the object that moved,
/// the volatile one): values whose list holds a face of the volatile object are neither
/// looked up nor trusted; what the pass computes is stored. A pass that rebuilt and refined
/// the receiver in full ends with [`ValueCache::end`] (only what the mesh uses now is kept, so
/// the cache is never larger than the mesh); a drag frame ends with
/// [`ValueCache::end_partial`] (the refinement's values are kept too, for the release, but
/// nothing that depends on the dragged object and was not used, so a long drag does not
/// grow it). Keys are 128-bit hashes of position and list.
#[derive(Clone, Debug, Default)]
pub(crate) struct ValueCache {
    values: KeyMap,
    pass: u32,
    volatile: Option<crate::model::ObjectId>,
    used: usize,
    /// How many values the last full pass kept.
    full_len: usize,
}

#[derive(Clone, Copy, Debug)]
struct CacheEntry {
    e: f64,
    /// The last pass that stored or used it.
    pass: u32,
    /// A Bloom filter of the objects of its list (bit `object % 64`).
    objects: u64,
}

fn object_bit(o: crate::model::ObjectId) -> u64 {
    1u64 << (o.0 % 64)
}

fn object_bits(objects: impl IntoIterator<Item = crate::model::ObjectId>) -> u64 {
    objects.into_iter().fold(0, |m, o| m | object_bit(o))
}

impl ValueCache {
    /// An empty cache.
    pub(crate) fn new() -> ValueCache {
        ValueCache::default()
    }

    /// Starts a pass in which `volatile` (if any) has moved since the last one.
    pub(crate) fn begin(&mut self, volatile: Option<crate::model::ObjectId>) {
        self.pass = self.pass.wrapping_add(1);
        self.volatile = volatile;
        self.used = 0;
    }

    /// Number of values kept.
    pub(crate) fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether a value with this list can be trusted in this pass.
    pub(crate) fn trusts(
        &self,
        scene: &crate::scene::Scene,
        list: impl IntoIterator<Item = FaceId>,
    ) -> bool {
        match self.volatile {
            None => true,
            Some(x) => list.into_iter().all(|f| scene.face(f).object != x),
        }
    }

    /// The value stored under `key` (which the caller has checked it [`trusts`](Self::trusts)).
    pub(crate) fn get(&mut self, key: u128) -> Option<f64> {
        let pass = self.pass;
        let e = self.values.get_mut(&key)?;
        if e.pass != pass {
            e.pass = pass;
            self.used += 1;
        }
        Some(e.e)
    }

    /// Stores a value computed in this pass for a list over `objects`.
    pub(crate) fn put(
        &mut self,
        key: u128,
        e: f64,
        objects: impl IntoIterator<Item = crate::model::ObjectId>,
    ) {
        self.put_bits(key, e, object_bits(objects));
    }

    /// The value stored under `key`, not marked as used (see [`SharedLookup`]).
    fn peek(&self, key: u128) -> Option<f64> {
        self.values.get(&key).map(|e| e.e)
    }

    /// Marks what `log` hit as used and stores what it computed, in its order: the cache is
    /// then as if its lookups had been made here.
    pub(crate) fn apply(&mut self, log: &CacheLog) {
        for &k in &log.hits {
            self.get(k);
        }
        for &(k, e, objects) in &log.new {
            self.put_bits(k, e, objects);
        }
    }

    fn put_bits(&mut self, key: u128, e: f64, objects: u64) {
        let old = self.values.insert(
            key,
            CacheEntry {
                e,
                pass: self.pass,
                objects,
            },
        );
        if old.is_none_or(|o| o.pass != self.pass) {
            self.used += 1;
        }
    }

    /// Ends a full pass: only the values it used are kept.
    pub(crate) fn end(&mut self) {
        let pass = self.pass;
        self.values.retain(|_, e| e.pass == pass);
        self.full_len = self.values.len();
    }

    /// Drops the values that may depend on `object` and were not used by the last pass.
    pub(crate) fn forget(&mut self, object: crate::model::ObjectId) {
        let pass = self.pass;
        let bit = object_bit(object);
        self.values
            .retain(|_, e| e.pass == pass || e.objects & bit == 0);
    }

    /// Ends a drag frame. Values it did not use may be kept (those that depend on the dragged
    /// object are never looked up while it is dragged, and the release ends with a full pass
    /// on every receiver the drag touched); but should the cache come to hold twice what the
    /// last full pass kept (plus a margin), those that may depend on the dragged object are
    /// dropped, and if that is not enough, all it did not use.
    pub(crate) fn end_partial(&mut self) {
        let bound = 2 * self.full_len.max(self.used) + 4096;
        if self.values.len() <= bound {
            return;
        }
        if let Some(x) = self.volatile {
            self.forget(x);
        }
        if self.values.len() > bound {
            let pass = self.pass;
            self.values.retain(|_, e| e.pass == pass);
        }
    }
}

/// The key of the value at `p` (the receiver's 2D frame) with occluder list `list`: two
/// 64-bit lanes, each a multiply-xorshift mix of the words with its own constants (128 bits, so
/// that no two keys of a receiver meet).
pub(crate) fn value_key(p: glam::DVec2, list: impl IntoIterator<Item = FaceId>) -> u128 {
    #[inline]
    fn mix(h: u64, w: u64, k: u64) -> u64 {
        let x = (h ^ w).wrapping_mul(k);
        x ^ (x >> 29)
    }
    const K1: u64 = 0x9e37_79b9_7f4a_7c15;
    const K2: u64 = 0xc2b2_ae3d_27d4_eb4f;
    let (mut a, mut b) = (0x243f_6a88_85a3_08d3u64, 0x1319_8a2e_0370_7344u64);
    let mut n = 0u64;
    for w in [p.x.to_bits(), p.y.to_bits()]
        .into_iter()
        .chain(list.into_iter().map(|f| f.0 as u64 | 1 << 40))
    {
        a = mix(a, w, K1);
        b = mix(b, w.rotate_left(17), K2);
        n += 1;
    }
    // Finalize (splitmix64), with the length.
    let fin = |mut z: u64| {
        z ^= n.wrapping_mul(0xff51_afd7_ed55_8ccd);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    ((fin(a) as u128) << 64) | fin(b) as u128
}

/// Hashes a key that is a hash already: its low 64 bits.
#[derive(Clone, Copy, Debug, Default)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) | b as u64;
        }
    }
    fn write_u128(&mut self, k: u128) {
        self.0 = k as u64;
    }
}

type KeyMap = std::collections::HashMap<u128, CacheEntry, std::hash::BuildHasherDefault<KeyHasher>>;

/// The exact value at `p` (2D, on the receiver) with `list`, from `cache` when it has it
/// (and trusts it); sets `computed` when it had to be computed.
pub(crate) fn cached_value(
    dm: &ReceiverDm,
    reference: &ExactReference,
    p: glam::DVec2,
    list: &[FaceId],
    scratch: &mut ReferenceScratch,
    cache: Option<&mut ValueCache>,
    computed: &mut bool,
) -> f64 {
    lookup_value(dm, reference, p, list, scratch, &mut { cache }, computed)
}

/// The exact value at `p` (2D, on the receiver) with `list`, from `store` when it trusts the
/// list and has the value, else computed (setting `computed`) and given to it.
pub(crate) fn lookup_value(
    dm: &ReceiverDm,
    reference: &ExactReference,
    p: glam::DVec2,
    list: &[FaceId],
    scratch: &mut ReferenceScratch,
    store: &mut impl Lookup,
    computed: &mut bool,
) -> f64 {
    let scene = reference.scene();
    let key = store
        .trusts(scene, list)
        .then(|| value_key(p, list.iter().copied()));
    if let Some(k) = key
        && let Some(e) = store.get(k)
    {
        return e;
    }
    *computed = true;
    let e = exact_value(dm, reference, p, list, scratch);
    if let Some(k) = key {
        store.put(
            k,
            e,
            object_bits(list.iter().map(|&f| scene.face(f).object)),
        );
    }
    e
}

/// The exact value at `p` (2D, on the receiver of `dm`) with `list`, computed.
pub(crate) fn exact_value(
    dm: &ReceiverDm,
    reference: &ExactReference,
    p: glam::DVec2,
    list: &[FaceId],
    scratch: &mut ReferenceScratch,
) -> f64 {
    let sp = SamplePoint {
        face: Some(dm.face),
        position: dm.frame.to_3d(p),
        normal: dm.frame.plane.normal,
    };
    reference.irradiance_with_occluders_scratch(&sp, list.iter().copied(), scratch)
}

/// Where [`lookup_value`] asks for a value before computing it, and gives it after.
pub(crate) trait Lookup {
    /// Whether values with `list` may be looked up and stored here.
    fn trusts(&self, scene: &crate::scene::Scene, list: &[FaceId]) -> bool;
    /// The value stored under `key`.
    fn get(&mut self, key: u128) -> Option<f64>;
    /// Stores a value computed for a list over the objects `objects` marks.
    fn put(&mut self, key: u128, e: f64, objects: u64);
}

impl Lookup for Option<&mut ValueCache> {
    fn trusts(&self, scene: &crate::scene::Scene, list: &[FaceId]) -> bool {
        self.as_ref()
            .is_some_and(|c| c.trusts(scene, list.iter().copied()))
    }

    fn get(&mut self, key: u128) -> Option<f64> {
        self.as_deref_mut()?.get(key)
    }

    fn put(&mut self, key: u128, e: f64, objects: u64) {
        if let Some(c) = self.as_deref_mut() {
            c.put_bits(key, e, objects);
        }
    }
}

/// What lookups through a shared cache hit and computed, to apply to it afterwards
/// ([`ValueCache::apply`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct CacheLog {
    hits: Vec<u128>,
    new: Vec<(u128, f64, u64)>,
}

/// A cache read by several threads at once: each looks values up without changing it and
/// logs its hits and the values it computed, applied afterwards in order. Where no two
/// threads ask for the same key (a vertex's values are at its own position), the cache ends
/// as the lookups one at a time leave it.
pub(crate) struct SharedLookup<'a> {
    /// The cache (none: every value computed).
    pub cache: Option<&'a ValueCache>,
    /// What this thread hit and computed.
    pub log: CacheLog,
}

impl Lookup for SharedLookup<'_> {
    fn trusts(&self, scene: &crate::scene::Scene, list: &[FaceId]) -> bool {
        self.cache
            .is_some_and(|c| c.trusts(scene, list.iter().copied()))
    }

    fn get(&mut self, key: u128) -> Option<f64> {
        let e = self.cache?.peek(key)?;
        self.log.hits.push(key);
        Some(e)
    }

    fn put(&mut self, key: u128, e: f64, objects: u64) {
        self.log.new.push((key, e, objects));
    }
}
