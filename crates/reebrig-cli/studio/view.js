// The 3-D view of the studio: the skinned mesh from the rig's GLB, the
// skeleton drawn over it (joints as spheres, bones as sticks), markers for
// the limb tips and the head, a rotation gizmo to pose a joint. Renders on
// demand only (a software renderer has no time to spare).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { TransformControls } from 'three/addons/controls/TransformControls.js';

const JOINT_COLOUR = 0xffaa22;
const PICKED_COLOUR = 0xff3355;
const TIP_COLOUR = 0x2255ff;
const HEAD_COLOUR = 0x22bb44;
const FOUND_COLOUR = 0x8899aa;

// A colour ramp: 0 dark blue, 0.33 cyan, 0.66 yellow, 1 red.
export function ramp(t) {
  const x = Math.min(1, Math.max(0, t));
  const stops = [[0.1, 0.15, 0.55], [0.1, 0.8, 0.9], [1.0, 0.9, 0.2], [0.9, 0.1, 0.1]];
  const s = x * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(s));
  const f = s - i;
  return stops[i].map((a, k) => a + (stops[i + 1][k] - a) * f);
}

export class View {
  // events: onPick({vertex, point}) for a click on the mesh,
  // onJoint(j) for a click on a joint, onHover(j or null, x, y).
  constructor(container, events) {
    this.container = container;
    this.events = events;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xdfe3e8);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, 2, 1.5);
    this.camera.add(sun);
    this.scene.add(this.camera);
    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.addEventListener('change', () => this.requestRender());
    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setMode('rotate');
    this.gizmo.setSpace('local');
    this.gizmo.addEventListener('dragging-changed', (e) => { this.orbit.enabled = !e.value; });
    this.gizmo.addEventListener('change', () => this.requestRender());
    this.scene.add(this.gizmo.getHelper());
    this.model = null;
    this.skinned = null;
    this.bones = [];
    this.joints = new THREE.Group();
    this.sticks = new THREE.Group();
    this.markers = new THREE.Group();
    for (const g of [this.joints, this.sticks, this.markers]) this.scene.add(g);
    this.size = 1;
    this.picked = null;
    this.pending = false;
    this.raycaster = new THREE.Raycaster();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    this.listen();
  }

  resize() {
    const w = this.container.clientWidth || 1;
    const h = this.container.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.render(); });
  }

  render() {
    this.updateSkeleton();
    this.renderer.render(this.scene, this.camera);
  }

  // Clicks (a press and release without moving) pick; moves hover.
  listen() {
    const el = this.renderer.domElement;
    let down = null;
    el.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    el.addEventListener('pointerup', (e) => {
      if (!down || this.gizmo.dragging) { down = null; return; }
      const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
      down = null;
      if (moved > 4) return;
      const j = this.jointAt(e);
      if (j !== null) { this.events.onJoint?.(j); return; }
      const hit = this.meshAt(e);
      if (hit) this.events.onPick?.(hit);
    });
    el.addEventListener('pointermove', (e) => {
      if (e.buttons) return;
      const j = this.jointAt(e);
      const r = el.getBoundingClientRect();
      this.events.onHover?.(j, e.clientX - r.left, e.clientY - r.top);
    });
  }

  ray(e) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    return this.raycaster;
  }

  jointAt(e) {
    if (!this.joints.children.length) return null;
    const hits = this.ray(e).intersectObjects(this.joints.children, false);
    return hits.length ? hits[0].object.userData.joint : null;
  }

  // The vertex of the mesh under the pointer: the corner of the face hit
  // nearest to the hit point (vertex ids are the file's: the GLB keeps them).
  meshAt(e) {
    if (!this.skinned) return null;
    const hits = this.ray(e).intersectObject(this.skinned, false);
    if (!hits.length) return null;
    const { face, point } = hits[0];
    let best = null;
    for (const v of [face.a, face.b, face.c]) {
      const d = this.vertexWorld(v).distanceTo(point);
      if (!best || d < best.d) best = { v, d };
    }
    return { vertex: best.v, point };
  }

  // The position of vertex v as drawn (skinned, in world space).
  vertexWorld(v) {
    const p = new THREE.Vector3();
    this.skinned.getVertexPosition(v, p);
    return p.applyMatrix4(this.skinned.matrixWorld);
  }

  // Shows the rig of `buffer` (a GLB); `fresh`: a new mesh, frame it.
  async setRig(buffer, fresh) {
    const gltf = await new GLTFLoader().parseAsync(buffer, '');
    let skinned = null;
    gltf.scene.traverse((o) => { if (o.isSkinnedMesh && !skinned) skinned = o; });
    if (!skinned) throw new Error('the GLB holds no skinned mesh');
    this.gizmo.detach();
    this.picked = null;
    if (this.model) {
      this.scene.remove(this.model);
      this.model.traverse((o) => { o.geometry?.dispose(); o.material?.dispose?.(); });
    }
    this.model = gltf.scene;
    this.skinned = skinned;
    skinned.material = new THREE.MeshStandardMaterial({ color: 0xd8c8b0, roughness: 0.8, side: THREE.DoubleSide });
    skinned.frustumCulled = false;
    if (!skinned.geometry.attributes.normal) skinned.geometry.computeVertexNormals();
    this.scene.add(this.model);
    this.model.updateMatrixWorld(true);
    this.bones = skinned.skeleton.bones;
    const box = new THREE.Box3().setFromBufferAttribute(skinned.geometry.attributes.position);
    box.applyMatrix4(skinned.matrixWorld);
    this.size = box.getSize(new THREE.Vector3()).length() || 1;
    this.buildSkeleton();
    if (fresh) this.frame(box);
    this.requestRender();
  }

  frame(box) {
    const c = box.getCenter(new THREE.Vector3());
    this.orbit.target.copy(c);
    this.camera.position.copy(c).add(new THREE.Vector3(0.55, 0.35, 1).normalize().multiplyScalar(this.size * 1.25));
    this.camera.near = this.size / 500;
    this.camera.far = this.size * 50;
    this.camera.updateProjectionMatrix();
    this.orbit.update();
  }

  // Joints as spheres and bones as sticks, drawn over the mesh.
  buildSkeleton() {
    for (const g of [this.joints, this.sticks]) {
      for (const o of [...g.children]) { o.geometry.dispose(); o.material.dispose(); g.remove(o); }
    }
    const r = this.size * 0.009;
    const sphere = new THREE.SphereGeometry(r, 12, 8);
    this.bones.forEach((bone, j) => {
      const m = new THREE.Mesh(sphere.clone(), overlay(JOINT_COLOUR));
      m.userData.joint = j;
      m.renderOrder = 11;
      this.joints.add(m);
      if (bone.parent && bone.parent.isBone) {
        const stick = new THREE.Mesh(new THREE.CylinderGeometry(r * 0.45, r * 0.45, 1, 6), overlay(0xffffff));
        stick.userData.bone = j;
        stick.userData.parent = this.bones.indexOf(bone.parent);
        stick.renderOrder = 10;
        this.sticks.add(stick);
      }
    });
    sphere.dispose();
  }

  updateSkeleton() {
    if (!this.model) return;
    this.model.updateMatrixWorld(true);
    const at = this.bones.map((b) => b.getWorldPosition(new THREE.Vector3()));
    this.joints.children.forEach((m, j) => {
      m.position.copy(at[j]);
      m.material.color.set(j === this.picked ? PICKED_COLOUR : JOINT_COLOUR);
    });
    // Markers follow their vertex as the mesh bends.
    for (const m of this.markers.children) m.position.copy(this.vertexWorld(m.userData.vertex));
    const up = new THREE.Vector3(0, 1, 0);
    for (const s of this.sticks.children) {
      const a = at[s.userData.parent];
      const b = at[s.userData.bone];
      const d = b.clone().sub(a);
      s.position.copy(a).addScaledVector(d, 0.5);
      s.scale.set(1, Math.max(d.length(), 1e-9), 1);
      s.quaternion.setFromUnitVectors(up, d.lengthSq() > 0 ? d.normalize() : up);
    }
  }

  // Colours per vertex (Float32Array of r, g, b), or null for plain.
  setColours(rgb) {
    if (!this.skinned) return;
    const g = this.skinned.geometry;
    const mat = this.skinned.material;
    if (rgb) {
      g.setAttribute('color', new THREE.BufferAttribute(rgb, 3));
      mat.vertexColors = true;
      mat.color.set(0xffffff);
    } else {
      g.deleteAttribute('color');
      mat.vertexColors = false;
      mat.color.set(0xd8c8b0);
    }
    mat.needsUpdate = true;
    this.requestRender();
  }

  // Markers at vertices: [{vertex, kind: 'tip' | 'head' | 'found'}].
  setMarkers(list) {
    for (const o of [...this.markers.children]) { o.geometry.dispose(); o.material.dispose(); this.markers.remove(o); }
    if (!this.skinned) return;
    const colours = { tip: TIP_COLOUR, head: HEAD_COLOUR, found: FOUND_COLOUR };
    for (const { vertex, kind } of list) {
      if (vertex >= this.skinned.geometry.attributes.position.count) continue;
      const r = this.size * (kind === 'found' ? 0.007 : 0.011);
      const m = new THREE.Mesh(new THREE.OctahedronGeometry(r), overlay(colours[kind]));
      m.renderOrder = 12;
      m.userData.vertex = vertex;
      m.position.copy(this.vertexWorld(vertex));
      this.markers.add(m);
    }
    this.requestRender();
  }

  // Pose mode: the rotation gizmo on joint j (null: none).
  pick(j) {
    this.picked = j;
    if (j === null || !this.bones[j]) this.gizmo.detach();
    else this.gizmo.attach(this.bones[j]);
    this.requestRender();
  }

  // Rotates joint j by `degrees` about its local axis ('x', 'y' or 'z'),
  // as a drag on the gizmo does.
  rotate(j, axis, degrees) {
    const b = this.bones[j];
    const v = new THREE.Vector3(axis === 'x' ? 1 : 0, axis === 'y' ? 1 : 0, axis === 'z' ? 1 : 0);
    b.rotateOnAxis(v, THREE.MathUtils.degToRad(degrees));
    this.requestRender();
  }

  restPose() {
    if (this.skinned) this.skinned.skeleton.pose();
    this.requestRender();
  }

  // Where joint j is drawn, in pixels of the canvas (for tests).
  jointOnScreen(j) {
    const p = this.bones[j].getWorldPosition(new THREE.Vector3()).project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height, z: p.z };
  }

  // Where vertex v is drawn, in pixels (for tests).
  vertexOnScreen(v) {
    const p = this.vertexWorld(v).project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height, z: p.z };
  }
}

// A material drawn over everything (the skeleton shows through the mesh).
function overlay(colour) {
  return new THREE.MeshBasicMaterial({ color: colour, depthTest: false, depthWrite: false, transparent: true, opacity: 0.95 });
}
