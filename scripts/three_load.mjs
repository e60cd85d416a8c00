// Loads GLB files with three.js GLTFLoader in plain node and checks the rig:
// a SkinnedMesh whose skeleton has as many bones as the skin has joints,
// bone names equal to the joint names, and a posed bone that moves the
// vertices bound to its subtree and no other vertex.
// Usage: node scripts/three_load.mjs FILE.glb [FILE.glb ...]; exits 1 on any failure.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { readFile } from 'node:fs/promises';
import { fileArgs } from './file_args.mjs';

function glbJson(buf) {
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  if (dv.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB');
  const len = dv.getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(buf.subarray(20, 20 + len)));
}

function parse(arrayBuffer) {
  return new Promise((resolve, reject) => new GLTFLoader().parse(arrayBuffer, '', resolve, reject));
}

async function check(file) {
  const buf = await readFile(file);
  const json = glbJson(buf);
  const jointNames = json.skins[0].joints.map((n) => json.nodes[n].name);
  const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  const gltf = await parse(ab);
  const skinned = [];
  gltf.scene.traverse((o) => {
    if (o.isSkinnedMesh) skinned.push(o);
  });
  if (skinned.length === 0) throw new Error('no SkinnedMesh');
  const mesh = skinned[0];
  const bones = mesh.skeleton.bones;
  if (bones.length !== jointNames.length)
    throw new Error(`${bones.length} bones but ${jointNames.length} skin joints`);
  // three.js sanitizes node names (PropertyBinding.sanitizeNodeName).
  const san = (s) => THREE.PropertyBinding.sanitizeNodeName(s ?? '');
  bones.forEach((b, k) => {
    if (b.name !== san(jointNames[k])) throw new Error(`bone ${k} is ${b.name}, joint is ${jointNames[k]}`);
  });
  const geom = mesh.geometry;
  const nv = geom.attributes.position.count;
  const si = geom.attributes.skinIndex;
  const sw = geom.attributes.skinWeight;

  // Pose test: the first bone with a child and with vertices bound to it.
  gltf.scene.updateMatrixWorld(true);
  const rest = [];
  const v = new THREE.Vector3();
  for (let i = 0; i < nv; i++) rest.push(mesh.getVertexPosition(i, v.clone()).clone());
  const sub = (k) => {
    const s = new Set();
    bones[k].traverse((o) => {
      const idx = bones.indexOf(o);
      if (idx >= 0) s.add(idx);
    });
    return s;
  };
  // Prefer a non-root bone so that some vertices must stay still.
  let k = -1;
  const candidates = [...bones.keys()].filter((b) => b > 0).concat([0]);
  for (const b of candidates) {
    if (k >= 0) break;
    if (!bones[b].children.some((c) => c.isBone)) continue;
    for (let i = 0; i < nv; i++) if (si.getX(i) === b && sw.getX(i) > 0.99) { k = b; break; }
  }
  let moved = 0, still = 0, wrong = 0;
  if (k >= 0) {
    const tree = sub(k);
    const pivot = new THREE.Vector3().setFromMatrixPosition(bones[k].matrixWorld);
    const axis = new THREE.Vector3(1, 0, 0).transformDirection(bones[k].matrixWorld);
    bones[k].rotateX(Math.PI / 4);
    gltf.scene.updateMatrixWorld(true);
    mesh.skeleton.update();
    for (let i = 0; i < nv; i++) {
      const p = mesh.getVertexPosition(i, new THREE.Vector3());
      const d = p.distanceTo(rest[i]);
      let inTree = true, outTree = true;
      for (let c = 0; c < 4; c++) {
        const w = [sw.getX(i), sw.getY(i), sw.getZ(i), sw.getW(i)][c];
        const j = [si.getX(i), si.getY(i), si.getZ(i), si.getW(i)][c];
        if (w > 0) { if (tree.has(j)) outTree = false; else inTree = false; }
      }
      const far = rest[i].clone().sub(pivot).cross(axis).length() > 1e-3; // off the rotation axis
      if (outTree) { if (d > 1e-5) wrong++; else still++; }
      if (inTree && far) { if (d < 1e-4) wrong++; else moved++; }
    }
  }
  if (k < 0) throw new Error('no bone with a child has vertices bound 100% to it: pose test not run');
  if (wrong > 0) throw new Error(`posing bone ${bones[k].name}: ${wrong} vertices wrong (${moved} moved, ${still} still)`);
  console.log(
    `${file}: three.js r${THREE.REVISION}: SkinnedMesh with ${bones.length} bones = ${jointNames.length} skin joints, ` +
      `${nv} vertices; rotating bone ${bones[k].name} 45 deg moved ${moved} vertices of its subtree, left ${still} others still`
  );
}

const files = fileArgs('node three_load.mjs FILE.glb [FILE.glb ...]');
let bad = 0;
for (const f of files) {
  try {
    await check(f);
  } catch (e) {
    console.log(`${f}: FAIL: ${e.message}`);
    bad++;
  }
}
process.exit(bad ? 1 : 0);
