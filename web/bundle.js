// Bundles src/report.js with three.js into one minified script: node bundle.js OUTFILE.
// (esbuild's API, which works whether or not npm ran esbuild's install script.)
require('esbuild').buildSync({
  entryPoints: [`${__dirname}/src/report.js`],
  bundle: true,
  minify: true,
  format: 'iife',
  outfile: process.argv[2],
  logLevel: 'warning',
});
