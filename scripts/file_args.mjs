// The FILE arguments of a script that checks one or more files: the command
// line after the script's path; with none, prints `usage` and exits 2.
export function fileArgs(usage) {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error(`usage: ${usage}`);
    process.exit(2);
  }
  return files;
}
