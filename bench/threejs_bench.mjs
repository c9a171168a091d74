// three.js with three-mesh-bvh, driven by bench/threejs.cpp: reads a mesh and rays that the
// benchmark wrote, builds a MeshBVH, casts every ray (raycastFirst, both sides, from 0 to tmax) in
// a loop `reps` times after one untimed, writes each ray's distance (Infinity on a miss) and prints its timings as
// one JSON line. Usage: node threejs_bench.mjs MODULES_DIR DATA_DIR REPS
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [modules, dir, repsText] = process.argv.slice(2);
const THREE = await import(pathToFileURL(join(modules, 'three/build/three.module.js')).href);
const { MeshBVH } = await import(pathToFileURL(join(modules, 'three-mesh-bvh/src/index.js')).href);

const floats = (name) => { const b = readFileSync(join(dir, name)); return new Float32Array(b.buffer, b.byteOffset, b.byteLength / 4); };
const vertices = floats('vertices.f32');
const indexBytes = readFileSync(join(dir, 'indices.u32'));
const indices = new Uint32Array(indexBytes.buffer, indexBytes.byteOffset, indexBytes.byteLength / 4);
const rays = floats('rays.f32');  // origin xyz, unit direction xyz, tmax
const n = rays.length / 7;

const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position', new THREE.BufferAttribute(vertices, 3));
geometry.setIndex(new THREE.BufferAttribute(indices, 1));
let start = performance.now();
const bvh = new MeshBVH(geometry);
const buildMs = performance.now() - start;

const distances = new Float32Array(n);
const ray = new THREE.Ray();
const times = [];
for (let r = 0; r <= Number(repsText); ++r) {  // the first, untimed, warms the JIT
  start = performance.now();
  for (let i = 0; i < n; ++i) {
    const k = 7 * i;
    ray.origin.set(rays[k], rays[k + 1], rays[k + 2]);
    ray.direction.set(rays[k + 3], rays[k + 4], rays[k + 5]);
    const hit = bvh.raycastFirst(ray, THREE.DoubleSide, 0, rays[k + 6]);
    distances[i] = hit ? hit.distance : Infinity;
  }
  if (r > 0) times.push(performance.now() - start);
}
times.sort((a, b) => a - b);
writeFileSync(join(dir, 'distances.f32'), Buffer.from(distances.buffer));
console.log(JSON.stringify({ three: Number(THREE.REVISION), build_ms: buildMs, trace_ms: times[times.length >> 1] }));
