// The bundle in 3D, read from its own files (manifest.json, the RAW16 heightmap, the
// splatmaps and layer textures, water outlines, placements and glTF assets).
// Bundles are in Unity's frame (left-handed, X east, Y up, Z north); three.js is
// right-handed: X is mirrored (x_three = -x_unity), quaternions become (x, -y, -z, w).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const params = new URLSearchParams(location.search);
const SHOT = params.get("shot") === "1";
const listParam = (name) => (params.get(name) || "").split(",").filter(Boolean);
const B = "/bundle/";
const MAX_TERRAIN_QUADS = 512; // per side: the heightmap is subsampled above this
const statusEl = document.getElementById("status");

async function fetchOk(path) {
  const r = await fetch(B + path);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r;
}
const getJson = async (path) => (await fetchOk(path)).json();
const getBytes = async (path) => (await fetchOk(path)).arrayBuffer();
async function getBitmap(path, flipY) {
  const blob = await (await fetchOk(path)).blob();
  return createImageBitmap(blob, {imageOrientation: flipY ? "flipY" : "none", premultiplyAlpha: "none",
                                  colorSpaceConversion: "none"});
}
const srgb = (c) => new THREE.Color().setRGB(c[0], c[1], c[2], THREE.SRGBColorSpace);
const unityPoint = (p) => new THREE.Vector3(-p[0], p[1], p[2]);
const unityQuat = (q) => new THREE.Quaternion(q[0], -q[1], -q[2], q[3]);

// --- terrain: the heightmap as a grid mesh, the splat blended in a shader
async function buildTerrain(manifest, maxTextures) {
  const t = manifest.terrain, R = t.heightmap.resolution, [px, py, pz] = t.position, [sx, sy, sz] = t.size;
  const view = new DataView(await getBytes(t.heightmap.path));
  if (view.byteLength !== R * R * 2) throw new Error(`heightmap: ${view.byteLength} bytes, expected ${R * R * 2}`);
  const step = Math.max(1, Math.ceil((R - 1) / MAX_TERRAIN_QUADS)), n = Math.floor((R - 1) / step) + 1;
  const pos = new Float32Array(n * n * 3), uv = new Float32Array(n * n * 2);
  let hMin = Infinity, hMax = -Infinity;
  for (let i = 0; i < n; i++) {        // rows: south -> north
    for (let j = 0; j < n; j++) {      // columns: west -> east
      const si = Math.min(i * step, R - 1), sj = Math.min(j * step, R - 1), k = i * n + j;
      const y = py + view.getUint16((si * R + sj) * 2, true) / 65535 * sy;
      hMin = Math.min(hMin, y); hMax = Math.max(hMax, y);
      pos.set([-(px + sj / (R - 1) * sx), y, pz + si / (R - 1) * sz], 3 * k);
      uv.set([sj / (R - 1), si / (R - 1)], 2 * k);
    }
  }
  const index = new Uint32Array((n - 1) * (n - 1) * 6);
  let m = 0;
  for (let i = 0; i < n - 1; i++) {
    for (let j = 0; j < n - 1; j++) {
      const a = i * n + j, b = a + n, c = a + 1, d = b + 1;
      index.set([a, c, b, c, d, b], m); m += 6; // counter-clockwise from above after the mirror
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute("uv", new THREE.BufferAttribute(uv, 2));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeVertexNormals();

  const layers = t.layers, K = t.splatmaps.length, L = layers.length;
  const splats = await Promise.all(t.splatmaps.map(async (s) => {
    const tex = new THREE.Texture(await getBitmap(s.path, true)); // PNG top row = north; v = 0 is south
    tex.colorSpace = THREE.NoColorSpace; tex.premultiplyAlpha = false; tex.flipY = false;
    tex.magFilter = THREE.LinearFilter; tex.minFilter = THREE.LinearFilter; tex.generateMipmaps = false;
    tex.needsUpdate = true;
    return tex;
  }));
  const textured = K + L <= maxTextures && layers.every((l) => l.albedo);
  const albedos = textured ? await Promise.all(layers.map(async (l) => {
    const tex = new THREE.Texture(await getBitmap(l.albedo, false));
    tex.colorSpace = THREE.SRGBColorSpace; tex.wrapS = tex.wrapT = THREE.RepeatWrapping; tex.flipY = false;
    tex.minFilter = THREE.LinearMipmapLinearFilter; tex.needsUpdate = true;
    return tex;
  })) : [];
  const uniforms = {
    useSplat: {value: 1.0}, sunDir: {value: new THREE.Vector3(-0.4, 0.8, -0.45).normalize()},
    terrainMin: {value: new THREE.Vector2(px, pz)}, terrainSize: {value: new THREE.Vector2(sx, sz)},
    meanColor: {value: layers.map((l) => srgb(l.mean_color || [0.5, 0.5, 0.5]))},
    tileSize: {value: layers.map((l) => new THREE.Vector2(...(l.tile_size || [10, 10])))},
    tileOffset: {value: layers.map((l) => new THREE.Vector2(...(l.tile_offset || [0, 0])))},
  };
  splats.forEach((s, k) => { uniforms[`splat${k}`] = {value: s}; });
  albedos.forEach((a, k) => { uniforms[`albedo${k}`] = {value: a}; });
  const channel = "rgba";
  let blend = "";
  for (let k = 0; k < L; k++) {
    const w = `w${k >> 2}.${channel[k & 3]}`;
    const c = textured ? `texture2D(albedo${k}, (ground + tileOffset[${k}]) / tileSize[${k}]).rgb` : `meanColor[${k}]`;
    blend += `  c += ${w} * ${c};\n`;
  }
  const material = new THREE.ShaderMaterial({
    uniforms,
    vertexShader: `
      varying vec2 vUv; varying vec3 vNormal; varying vec2 vGround;
      void main() {
        vUv = uv; vNormal = normal; vGround = vec2(-position.x, position.z);
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      }`,
    fragmentShader: `
      uniform float useSplat; uniform vec3 sunDir; uniform vec2 terrainMin, terrainSize;
      uniform vec3 meanColor[${L}]; uniform vec2 tileSize[${L}]; uniform vec2 tileOffset[${L}];
      ${splats.map((_, k) => `uniform sampler2D splat${k};`).join(" ")}
      ${albedos.map((_, k) => `uniform sampler2D albedo${k};`).join(" ")}
      varying vec2 vUv; varying vec3 vNormal; varying vec2 vGround;
      void main() {
        vec2 ground = vGround - terrainMin;
        ${splats.map((_, k) => `vec4 w${k} = texture2D(splat${k}, vUv);`).join(" ")}
        vec3 c = vec3(0.0);
${blend}
        vec3 base = mix(vec3(0.42), c, useSplat);
        float light = 0.45 + 0.7 * max(dot(normalize(vNormal), sunDir), 0.0);
        gl_FragColor = vec4(base * light, 1.0);
        #include <colorspace_fragment>
      }`,
  });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = "terrain";
  return {mesh, material, hMin, hMax, quads: n - 1, textured};
}

// --- water: each body's outline at its level
function buildWater(manifest) {
  const group = new THREE.Group();
  group.name = "water";
  for (const body of manifest.water || []) {
    const shape = new THREE.Shape(body.outline.map(([x, z]) => new THREE.Vector2(-x, -z)));
    const geometry = new THREE.ShapeGeometry(shape);
    geometry.rotateX(-Math.PI / 2); // (x, y) -> (x, 0, -y): (-x_unity, -z_unity) -> (-x_unity, 0, z_unity)
    const material = new THREE.MeshLambertMaterial({color: srgb(body.color || [0.15, 0.35, 0.45]),
                                                    transparent: true, opacity: 0.8, side: THREE.DoubleSide,
                                                    depthWrite: false});
    const mesh = new THREE.Mesh(geometry, material);
    mesh.position.y = body.level;
    mesh.renderOrder = 1;
    group.add(mesh);
  }
  return group;
}

// --- prefabs and trees: one InstancedMesh per asset mesh
async function instanced(url, matrices, colors, name) {
  const gltf = await new GLTFLoader().loadAsync(url);
  gltf.scene.updateMatrixWorld(true);
  const group = new THREE.Group();
  gltf.scene.traverse((node) => {
    if (!node.isMesh) return;
    const im = new THREE.InstancedMesh(node.geometry, node.material, matrices.length);
    im.name = name;
    const m = new THREE.Matrix4();
    matrices.forEach((mat, k) => {
      im.setMatrixAt(k, m.multiplyMatrices(mat, node.matrixWorld));
      if (colors) im.setColorAt(k, colors[k]);
    });
    im.computeBoundingSphere();
    group.add(im);
  });
  return group;
}

async function buildObjects(manifest, placements) {
  const assets = Object.fromEntries((manifest.assets || []).map((a) => [a.id, a]));
  const prefabs = new THREE.Group(); prefabs.name = "prefabs";
  const trees = new THREE.Group(); trees.name = "trees";
  const byAsset = new Map();
  for (const p of placements.prefabs || []) {
    const mat = new THREE.Matrix4().compose(unityPoint(p.position), unityQuat(p.rotation), new THREE.Vector3(...p.scale));
    if (!byAsset.has(p.asset)) byAsset.set(p.asset, []);
    byAsset.get(p.asset).push(mat);
  }
  const jobs = [...byAsset].map(async ([id, mats]) => prefabs.add(await instanced(B + assets[id].path, mats, null, id)));
  const protos = Object.fromEntries(((manifest.trees || {}).prototypes || []).map((p) => [p.id, p.asset]));
  const byProto = new Map();
  for (const t of placements.trees || []) {
    const q = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), -t.rotation_rad);
    const mat = new THREE.Matrix4().compose(unityPoint(t.position), q, new THREE.Vector3(t.width_scale, t.height_scale, t.width_scale));
    if (!byProto.has(t.prototype)) byProto.set(t.prototype, {mats: [], colors: []});
    byProto.get(t.prototype).mats.push(mat);
    byProto.get(t.prototype).colors.push(srgb(t.color || [1, 1, 1]));
  }
  jobs.push(...[...byProto].map(async ([id, {mats, colors}]) =>
    trees.add(await instanced(B + assets[protos[id]].path, mats, colors, id))));
  await Promise.all(jobs);
  return {prefabs, trees, nPrefabs: (placements.prefabs || []).length, nTrees: (placements.trees || []).length};
}

// --- the side panel: the build report's numbers
function row(label, value) {
  return `<tr><td>${label}</td><td class="n">${value}</td></tr>`;
}
function showReport(manifest, report, terrain) {
  const t = manifest.terrain, c = report.counts || {};
  let html = "<table>";
  html += row("terrain", `${t.size[0]} x ${t.size[2]} m`);
  html += row("heights", `${terrain.hMin.toFixed(1)} .. ${terrain.hMax.toFixed(1)} m`);
  html += row("heightmap", `${t.heightmap.resolution}<sup>2</sup>`);
  html += row("alphamap", `${t.alphamap_resolution}<sup>2</sup>`);
  for (const [k, v] of Object.entries(c)) html += row(k.replace(/_/g, " "), v);
  html += "</table>";
  if (report.calibration) {
    const cal = report.calibration;
    html += "<h2>Depth calibration</h2><table>" + row("kind", cal.kind) + row("scale", Number(cal.scale).toPrecision(4));
    if (cal.scale_rel_sigma !== undefined) html += row("scale rel. sigma", Number(cal.scale_rel_sigma).toPrecision(3));
    html += "</table>";
  }
  const fid = (report.sketch || {}).layout_fidelity_iou;
  if (fid) {
    html += "<h2>Layout fidelity (IoU)</h2><table>";
    for (const [k, v] of Object.entries(fid)) html += row(k, `${v.iou.toFixed(3)} (${Math.round(v.drawn_m2)} m² drawn)`);
    html += "</table>";
  }
  const placed = (report.objects || {}).placed;
  if (placed) {
    html += "<h2>Objects placed</h2><table>";
    for (const [k, v] of Object.entries(placed)) html += row(k, v);
    html += "</table>";
  }
  const warnings = report.warnings || [];
  if (warnings.length) {
    const codes = {};
    for (const w of warnings) codes[w.code] = (codes[w.code] || 0) + 1;
    html += "<h2>Warnings</h2><table>";
    for (const [k, v] of Object.entries(codes)) html += row(k, v);
    html += "</table>";
  }
  document.getElementById("report").innerHTML = html;
}

async function main() {
  const manifest = await getJson("manifest.json");
  const [placements, report] = await Promise.all([
    manifest.placements ? getJson(manifest.placements) : {prefabs: [], trees: []},
    manifest.report ? getJson(manifest.report) : {}]);
  document.getElementById("title").textContent = `${manifest.generator.name} ${manifest.generator.version} bundle`;

  const container = document.getElementById("view");
  // A screenshot has the size asked for, whatever the headless window's.
  const size = () => SHOT ? [Number(params.get("w")) || 1280, Number(params.get("h")) || 800]
                          : [container.clientWidth, container.clientHeight];
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: SHOT});
  renderer.setPixelRatio(SHOT ? 1 : window.devicePixelRatio);
  renderer.setSize(...size());
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x9fb8cc);
  scene.add(new THREE.HemisphereLight(0xdde8ff, 0x505040, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(-0.4, 0.8, -0.45);
  scene.add(sun);

  const terrain = await buildTerrain(manifest, renderer.capabilities.maxTextures);
  scene.add(terrain.mesh);
  const water = buildWater(manifest);
  scene.add(water);
  const objects = await buildObjects(manifest, placements);
  scene.add(objects.prefabs, objects.trees);
  showReport(manifest, report, terrain);

  const t = manifest.terrain, [px, , pz] = t.position, [sx, , sz] = t.size;
  const center = new THREE.Vector3(-(px + sx / 2), (terrain.hMin + terrain.hMax) / 2, pz + sz / 2);
  const extent = Math.max(sx, sz);
  const camera = new THREE.PerspectiveCamera(40, size()[0] / size()[1], extent / 500, extent * 20);
  // From the south-west, 35 degrees up: the isometric view sketches are drawn in.
  camera.position.copy(center).add(new THREE.Vector3(0.75 * extent, 0.75 * extent, -0.75 * extent));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.maxPolarAngle = Math.PI / 2 - 0.02;
  controls.update();
  const render = () => renderer.render(scene, camera);
  controls.addEventListener("change", render);
  window.addEventListener("resize", () => {
    camera.aspect = size()[0] / size()[1];
    camera.updateProjectionMatrix();
    renderer.setSize(...size());
    render();
  });

  // Layer toggles.
  const layers = {
    terrain: [`terrain (${terrain.quads}² quads)`, (on) => { terrain.mesh.visible = on; }],
    splat: [`splat (${t.layers.length} layers${terrain.textured ? ", textured" : ""})`,
            (on) => { terrain.material.uniforms.useSplat.value = on ? 1.0 : 0.0; }],
    water: [`water (${(manifest.water || []).length})`, (on) => { water.visible = on; }],
    prefabs: [`prefabs (${objects.nPrefabs})`, (on) => { objects.prefabs.visible = on; }],
    trees: [`trees (${objects.nTrees})`, (on) => { objects.trees.visible = on; }],
  };
  const box = document.getElementById("layers");
  for (const [name, [label, apply]] of Object.entries(layers)) {
    const el = document.createElement("label");
    el.innerHTML = `<input type="checkbox" id="layer-${name}" checked> ${label}`;
    el.querySelector("input").addEventListener("change", (e) => { apply(e.target.checked); render(); });
    box.appendChild(el);
  }
  const click = (name) => {
    const el = document.getElementById(`layer-${name}`);
    if (!el) throw new Error(`no layer ${name}; layers: ${Object.keys(layers).join(", ")}`);
    el.click();
  };
  render();
  statusEl.textContent = "";

  if (!SHOT || params.get("live") === "1") {
    const events = new EventSource("/events");
    events.onmessage = (e) => { if (e.data === "reload") location.reload(); };
    events.onerror = () => { statusEl.textContent = "the viewer server stopped; reload the page when it runs again"; };
  }
  if (SHOT) {
    const post = (body) => fetch("/report", {method: "POST", body: JSON.stringify(body)});
    listParam("hide").forEach(click);
    render();
    await post({kind: "shot", png: renderer.domElement.toDataURL("image/png")});
    for (const name of listParam("toggle")) {
      click(name);
      render();
      await post({kind: "shot", png: renderer.domElement.toDataURL("image/png")});
    }
    await post({kind: "done", info: {layers: Object.keys(layers), triangles: renderer.info.render.triangles,
                                     textured: terrain.textured, errors: window.__s2sErrors.length}});
  }
}

main().catch((e) => {
  statusEl.textContent = `error: ${e.message}`;
  console.error(`viewer: ${e.stack || e}`);
  if (SHOT) fetch("/report", {method: "POST", body: JSON.stringify({kind: "done", info: {}})});
});
