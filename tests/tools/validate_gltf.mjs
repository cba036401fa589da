// Runs the Khronos glTF-Validator (tools/gltf-validator/, pinned) on every .gltf and .glb file of a folder
// and writes its messages per file as JSON:
//   {"validator": VERSION, "files": {"NAME": {"messages": [{"code", "severity", "pointer", "message"}]}}}
// severity: 0 error, 1 warning, 2 information, 3 hint. A file the validator refuses to read at all
// (its promise rejects) gets one message of code VALIDATOR_REJECTED, severity 0; one it crashes on, no
// messages and "crashed": MESSAGE.
// usage: node validate_gltf.mjs DIR [OUT.json]   (stdout without OUT)
// A file is read as GLB when it starts with "glTF", as Tessera's loader decides, and as JSON otherwise.
// External resources (uri) are read beside the file; a uri that leaves the folder is not resolved.
import { readFileSync, readdirSync, writeFileSync } from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const validatorDir = path.resolve(here, "../../tools/gltf-validator");
const validator = createRequire(path.join(validatorDir, "package.json"))("gltf-validator");

const [dir, out] = process.argv.slice(2);
if (!dir) {
    console.error("usage: node validate_gltf.mjs DIR [OUT.json]");
    process.exit(2);
}

function externalResource(folder) {
    return (uri) => {
        const file = path.resolve(folder, decodeURIComponent(uri));
        if (path.relative(folder, file).startsWith("..") || path.isAbsolute(path.relative(folder, file)))
            return Promise.reject(new Error(`'${uri}' is outside the folder`));
        try {
            return Promise.resolve(new Uint8Array(readFileSync(file)));
        } catch (e) {
            return Promise.reject(e.message);
        }
    };
}

// The validator can also fail outside its promise (2.0.0-dev.3.10 overflows its stack on a GLB buffer of
// byteLength 0): such a file is recorded as {"crashed": MESSAGE}, with no verdict, and the run goes on.
let onCrash = null;
process.on("uncaughtException", (e) => {
    if (!onCrash) throw e;
    onCrash(e);
});

const names = readdirSync(dir).filter((n) => /\.(gltf|glb)$/.test(n)).sort();
const files = {};
for (const name of names) {
    const bytes = new Uint8Array(readFileSync(path.join(dir, name)));
    const glb = bytes.length >= 4 && String.fromCharCode(...bytes.subarray(0, 4)) === "glTF";
    try {
        const report = await new Promise((resolve, reject) => {
            onCrash = (e) => reject({ crashed: String(e) });
            validator
                .validateBytes(bytes, {
                    uri: name,
                    format: glb ? "glb" : "gltf",
                    maxIssues: 0,
                    writeTimestamp: false,
                    externalResourceFunction: externalResource(path.resolve(dir)),
                })
                .then(resolve, reject);
        });
        files[name] = {
            messages: report.issues.messages.map(({ code, severity, pointer, message }) => ({
                code,
                severity,
                pointer: pointer ?? "",
                message,
            })),
        };
    } catch (e) {
        if (e && e.crashed) files[name] = { crashed: e.crashed, messages: [] };
        else files[name] = { messages: [{ code: "VALIDATOR_REJECTED", severity: 0, pointer: "", message: String(e) }] };
    } finally {
        onCrash = null;
    }
}
const text = JSON.stringify({ validator: validator.version(), files }, null, 1) + "\n";
if (out) writeFileSync(out, text);
else process.stdout.write(text);
