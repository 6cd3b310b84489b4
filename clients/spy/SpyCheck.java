// Headless check of sgad-spy: builds lcm-spy's own type database (the classpath scan
// lcm.spy.Spy runs at start-up) and reports which sgad types it discovered.
// Usage: java -cp lcm.jar:sgad_lcmtypes.jar:sgad_spy_check.jar SpyCheck <expected count>
import java.lang.reflect.Field;
import java.util.Map;
import java.util.TreeSet;

public class SpyCheck {
  public static void main(String[] args) throws Exception {
    int expected = args.length > 0 ? Integer.parseInt(args[0]) : -1;
    lcm.spy.LCMTypeDatabase db = new lcm.spy.LCMTypeDatabase();
    Field field = lcm.spy.LCMTypeDatabase.class.getDeclaredField("classes");
    field.setAccessible(true);
    Map<?, ?> classes = (Map<?, ?>) field.get(db);
    TreeSet<String> ours = new TreeSet<String>();
    for (Map.Entry<?, ?> e : classes.entrySet()) {
      Class<?> c = (Class<?>) e.getValue();
      // Found by fingerprint, exactly as lcm-spy looks types up for incoming messages.
      if (c.getName().startsWith("sgad.") && db.getClassByFingerprint((Long) e.getKey()) == c) {
        ours.add(c.getName());
      }
    }
    System.out.println("sgad-spy: lcm-spy discovers " + ours.size() + " sgad types"
        + (expected >= 0 ? " (lcmtypes/ defines " + expected + ")" : "") + ": "
        + String.join(", ", ours));
    System.exit(expected < 0 || ours.size() == expected ? 0 : 1);
  }
}
