// The 3-D view: the robot's collision geometry, A, B and the obstacles, posed from the data's
// per-state and per-frame body poses (base frame, z up), with contact points and normals.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const KIND_COLORS = {
  link: 0xe8862a,
  A: 0x2f6fd6,
  B: 0xb9a27a,
  obstacle: 0x8e959e,
};

// [x, y, z, qw, qx, qy, qz] -> position and quaternion of an Object3D.
function applyPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[4], pose[5], pose[6], pose[3]);
}

// Poses between two frames' poses ({body name: pose}) at s in [0, 1]: positions linearly,
// orientations along the shorter great arc. A body missing from `b` keeps its pose in `a`.
const qa = new THREE.Quaternion();
const qb = new THREE.Quaternion();
export function interpolatePoses(a, b, s) {
  if (s <= 0 || a === b) return a;
  const out = {};
  for (const [name, p] of Object.entries(a)) {
    const q = b[name];
    if (!q) { out[name] = p; continue; }
    qa.set(p[4], p[5], p[6], p[3]);
    qb.set(q[4], q[5], q[6], q[3]);
    qa.slerp(qb, s);
    out[name] = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]), p[2] + s * (q[2] - p[2]),
      qa.w, qa.x, qa.y, qa.z];
  }
  return out;
}

function makeGeometry(mesh) {
  const indexed = new THREE.BufferGeometry();
  indexed.setAttribute('position', new THREE.Float32BufferAttribute(mesh.vertices, 3));
  indexed.setIndex(mesh.triangles);
  const flat = indexed.toNonIndexed();
  flat.computeVertexNormals();
  return { flat, edges: new THREE.EdgesGeometry(indexed, 25) };
}

export class Scene {
  constructor(canvas, data) {
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf7f8fa);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.render());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(3, -2, 6);
    this.scene.add(sun);
    const fill = new THREE.DirectionalLight(0xffffff, 0.6);
    fill.position.set(-4, 3, 2);
    this.scene.add(fill);

    const geometries = {};
    for (const [name, mesh] of Object.entries(data.meshes)) geometries[name] = makeGeometry(mesh);
    this.bodies = new Map();
    for (const body of data.bodies) {
      const group = new THREE.Group();
      group.name = body.name;
      const color = KIND_COLORS[body.kind] ?? 0x999999;
      // A is see-through a little, so that contacts under it show.
      const opacity = { A: 0.8, B: 0.92, obstacle: 0.92 }[body.kind] ?? 1.0;
      const material = new THREE.MeshStandardMaterial({ color, roughness: 0.65, metalness: 0.05,
        transparent: true, opacity });
      const edgeMaterial = new THREE.LineBasicMaterial({ color: 0x333333, transparent: true, opacity: 0.35 });
      for (const shape of body.shapes) {
        const g = geometries[shape.mesh];
        if (!g) throw new Error(`body ${body.name}: unknown mesh ${shape.mesh}`);
        const holder = new THREE.Group();
        applyPose(holder, shape.pose);
        holder.add(new THREE.Mesh(g.flat, material));
        holder.add(new THREE.LineSegments(g.edges, edgeMaterial));
        group.add(holder);
      }
      if (body.pose) applyPose(group, body.pose);
      this.scene.add(group);
      this.bodies.set(body.name, { group, material, kind: body.kind, rest: body.pose });
    }

    this.bounds = new THREE.Box3();
    for (const b of this.bodies.values()) this.bounds.expandByObject(b.group);
    if (this.bounds.isEmpty()) this.bounds.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
    const size = this.bounds.getSize(new THREE.Vector3());
    this.extent = Math.max(size.x, size.y, size.z, 0.1);

    // The floor grid in the base frame's xy plane.
    const grid = new THREE.GridHelper(Math.ceil(this.extent * 2), Math.ceil(this.extent * 2) * 4,
      0xb8bcc4, 0xdfe2e7);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.3));

    // Contact size from A's size (the paper's figures draw normals about A's size).
    let aSize = 0.1;
    const a = [...this.bodies.values()].find((b) => b.kind === 'A');
    if (a) {
      const box = new THREE.Box3().setFromObject(a.group);
      if (!box.isEmpty()) aSize = box.getSize(new THREE.Vector3()).length();
    }
    this.normalLength = Math.max(0.8 * aSize, 0.02);
    this.pointRadius = Math.max(0.035 * aSize, 0.003);
    this.contacts = new THREE.Group();
    this.scene.add(this.contacts);
    this.pointGeometry = new THREE.SphereGeometry(this.pointRadius, 16, 12);
    this.pointMaterial = new THREE.MeshBasicMaterial({ color: 0xd0021b, depthTest: false });
    this.headLength = 0.25 * this.normalLength;
    this.shaftLength = this.normalLength - this.headLength;
    this.shaftGeometry = new THREE.CylinderGeometry(0.3 * this.pointRadius, 0.3 * this.pointRadius,
      this.shaftLength, 10);
    this.headGeometry = new THREE.ConeGeometry(0.9 * this.pointRadius, this.headLength, 14);
    this.arrowMaterial = new THREE.MeshBasicMaterial({ color: 0xd0021b, depthTest: false });

    // Ghosts: A at each configuration of the selected state but the one shown, to click.
    const aBody = [...this.bodies.values()].find((b) => b.kind === 'A');
    this.aShapes = aBody ? data.bodies.find((b) => b.kind === 'A').shapes.map((sh) => ({
      geometry: geometries[sh.mesh], pose: sh.pose })) : [];
    this.ghosts = new THREE.Group();
    this.scene.add(this.ghosts);
    this.ghostMaterials = {
      reached: new THREE.MeshBasicMaterial({ color: 0x0b63c5, transparent: true, opacity: 0.22, depthWrite: false }),
      notReached: new THREE.MeshBasicMaterial({ color: 0x2f8f46, transparent: true, opacity: 0.22, depthWrite: false }),
      edges: new THREE.LineBasicMaterial({ color: 0x1d2330, transparent: true, opacity: 0.5 }),
    };
    this.raycaster = new THREE.Raycaster();

    // The shaders compile in the background (a software rasterizer takes seconds): the graph is
    // usable meanwhile; the first frame is drawn once they are ready.
    // A ghost, a number label and a contact, hidden from view, compile with the rest.
    this.compiled = false;
    const warm = new THREE.Group();
    const box = new THREE.BoxGeometry(1e-3, 1e-3, 1e-3);
    warm.add(new THREE.Mesh(box, this.ghostMaterials.reached), new THREE.Mesh(box, this.ghostMaterials.notReached),
      new THREE.LineSegments(new THREE.EdgesGeometry(box), this.ghostMaterials.edges), this.numberLabel(0),
      new THREE.Mesh(this.pointGeometry, this.pointMaterial));
    this.scene.add(warm);
    this.renderer.compileAsync(this.scene, this.camera).then(() => {
      this.scene.remove(warm);
      this.compiled = true;
      this.render();
    });

    this.resize();
    this.fitCamera();
    new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
  }

  // Looks at `box` (default: the whole scene) from the front right, so that its bounding
  // sphere fills the view.
  // The box around every visible body as posed now.
  currentBounds() {
    const box = new THREE.Box3();
    for (const b of this.bodies.values()) if (b.group.visible) box.expandByObject(b.group);
    return box.isEmpty() ? this.bounds : box;
  }

  fitCamera(box = this.currentBounds()) {
    const center = box.getCenter(new THREE.Vector3());
    const r = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 0.05);
    const dir = new THREE.Vector3(1.0, -1.35, 0.75).normalize();
    const vfov = THREE.MathUtils.degToRad(this.camera.fov);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * Math.max(this.camera.aspect, 0.2));
    const distance = (1.05 * r) / Math.sin(Math.min(vfov, hfov) / 2);
    this.camera.position.copy(center).addScaledVector(dir, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 50;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
  }

  // The box around A (where it is now) and B, with a margin: the close-up of the paper's
  // contact figures.
  partsBox() {
    const box = new THREE.Box3();
    for (const b of this.bodies.values()) {
      if ((b.kind === 'A' || b.kind === 'B') && b.group.visible) box.expandByObject(b.group);
    }
    return box.isEmpty() ? this.bounds : box;
  }

  view(which) {
    this.fitCamera(which === 'parts' ? this.partsBox() : this.currentBounds());
    this.render();
  }

  resize() {
    const parent = this.canvas.parentElement;
    const w = Math.max(1, parent.clientWidth);
    const h = Math.max(1, parent.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.controls) this.render();
  }

  // poses: {body name: pose}; bodies of the robot missing from it are drawn as ghosts.
  setPoses(poses, ghostMissingLinks) {
    for (const [name, b] of this.bodies) {
      const pose = poses[name];
      if (pose) {
        applyPose(b.group, pose);
        b.group.visible = true;
        if (b.kind === 'link') b.material.opacity = 1.0;
        if (b.kind === 'A') b.material.opacity = 0.8;
      } else if (b.kind === 'link' || b.kind === 'A') {
        b.material.opacity = ghostMissingLinks ? 0.18 : 1.0;
        if (b.kind === 'A' && ghostMissingLinks) b.group.visible = false;
      }
    }
  }

  // The pose a body is drawn at now, [x, y, z, qw, qx, qy, qz] (null: no such body).
  bodyPose(name) {
    const b = this.bodies.get(name);
    if (!b) return null;
    const p = b.group.position;
    const q = b.group.quaternion;
    return [p.x, p.y, p.z, q.w, q.x, q.y, q.z];
  }

  // The body's world matrix as drawn now (16 numbers, column-major; null: no such body).
  bodyMatrix(name) {
    const b = this.bodies.get(name);
    if (!b) return null;
    b.group.updateMatrixWorld();
    return b.group.matrixWorld.toArray();
  }

  // The number of contacts drawn now.
  contactCount() { return this.contacts.children.length / 2; }

  setContacts(contacts) {
    this.contacts.clear();
    for (const c of contacts || []) {
      const p = new THREE.Vector3(...c.point);
      const n = new THREE.Vector3(...c.normal).normalize();
      const dot = new THREE.Mesh(this.pointGeometry, this.pointMaterial);
      dot.position.copy(p);
      dot.renderOrder = 10;
      this.contacts.add(dot);
      // The normal from B into A: a shaft and a head along n, drawn over everything like
      // the contact figures of the paper.
      const arrow = new THREE.Group();
      const shaft = new THREE.Mesh(this.shaftGeometry, this.arrowMaterial);
      shaft.position.y = 0.5 * this.shaftLength;
      const head = new THREE.Mesh(this.headGeometry, this.arrowMaterial);
      head.position.y = this.shaftLength + 0.5 * this.headLength;
      shaft.renderOrder = head.renderOrder = 10;
      arrow.add(shaft, head);
      arrow.position.copy(p);
      arrow.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), n);
      this.contacts.add(arrow);
    }
  }

  // Ghosts of A: list [{k, pose (A's), reached}] (empty: none).
  setGhosts(list) {
    for (const g of this.ghosts.children) g.traverse((o) => { if (o.userData.label) o.material.map.dispose(); });
    this.ghosts.clear();
    for (const { k, pose, reached } of list) {
      const group = new THREE.Group();
      group.userData.configuration = k;
      applyPose(group, pose);
      const material = reached ? this.ghostMaterials.reached : this.ghostMaterials.notReached;
      for (const shape of this.aShapes) {
        const holder = new THREE.Group();
        applyPose(holder, shape.pose);
        const mesh = new THREE.Mesh(shape.geometry.flat, material);
        mesh.userData.configuration = k;
        holder.add(mesh, new THREE.LineSegments(shape.geometry.edges, this.ghostMaterials.edges));
        group.add(holder);
      }
      group.add(this.numberLabel(k));
      this.ghosts.add(group);
    }
  }

  // A sprite with the configuration's number, drawn over everything at a fixed screen size.
  numberLabel(k) {
    const canvas = document.createElement('canvas');
    canvas.width = 64;
    canvas.height = 64;
    const ctx = canvas.getContext('2d');
    ctx.fillStyle = 'rgba(29, 35, 48, 0.85)';
    ctx.beginPath();
    ctx.arc(32, 32, 30, 0, 2 * Math.PI);
    ctx.fill();
    ctx.fillStyle = '#ffffff';
    ctx.font = 'bold 34px sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(String(k), 32, 34);
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas),
      depthTest: false, sizeAttenuation: false }));
    sprite.scale.set(0.035, 0.035, 1);
    sprite.renderOrder = 20;
    sprite.userData.label = true;
    sprite.userData.configuration = k;
    return sprite;
  }

  // The configuration whose ghost is under the client point (x, y), or -1.
  pickGhost(x, y) {
    if (!this.ghosts.children.length) return -1;
    const r = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hit = this.raycaster.intersectObjects(this.ghosts.children, true)
      .find((h) => h.object.userData.configuration !== undefined);
    return hit ? hit.object.userData.configuration : -1;
  }

  // Client coordinates of a ghost's centre (null: no ghost k).
  ghostPoint(k) {
    const g = this.ghosts.children.find((c) => c.userData.configuration === k);
    if (!g) return null;
    const p = new THREE.Box3().setFromObject(g.children[0] || g).getCenter(new THREE.Vector3()).project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return { x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height };
  }

  ghostCount() { return this.ghosts.children.length; }

  // Draws the scene at the next frame, once however many changes come before it (a software
  // rasterizer takes long per frame).
  render() {
    if (this.pending || !this.compiled) return;
    this.pending = requestAnimationFrame(() => {
      this.pending = 0;
      this.renderer.render(this.scene, this.camera);
    });
  }
}
