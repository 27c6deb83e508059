// Saving a file from the page: every download of the app (plots, plans, gait files, results).

/** Offer `blob` as a download named `name`. */
export function saveBlob(blob: Blob, name: string): void {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}
